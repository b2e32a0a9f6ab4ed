"""Sphinx configuration of planarmp's API reference (`make docs`: HTML in out/api, warnings are errors)."""
project = "planarmp"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "undoc-members": False}
default_role = "code"  # `name` in a docstring is code, as the docstrings write it
html_theme = "alabaster"
exclude_patterns = ["_build"]
nitpicky = False
suppress_warnings = ["autodoc.import_object"]
