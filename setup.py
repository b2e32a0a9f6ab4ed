"""Build hook: a wheel carries planarmp's compiled kernels for the portable CPU target, so that
its first plan loads machine code instead of compiling it (see planarmp/jit/compiled.py).

An editable install builds nothing here (kernels compile on first use, into the user's cache);
`PLANARMP_SHIP_KERNELS=0` builds a wheel without them.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithKernels(build_py):
    def run(self):
        super().run()
        lib = Path(self.build_lib).resolve()
        shutil.rmtree(lib / "planarmp" / "_kernels", ignore_errors=True)  # an earlier build's
        if getattr(self, "editable_mode", False) or os.environ.get("PLANARMP_SHIP_KERNELS", "1") == "0":
            return
        # prepended: pip's isolated build environment lives on PYTHONPATH too
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(lib), os.environ.get("PYTHONPATH")])))
        subprocess.run([sys.executable, "-m", "planarmp.jit.ship", str(lib / "planarmp")], env=env, check=True)


setup(cmdclass={"build_py": BuildPyWithKernels})
