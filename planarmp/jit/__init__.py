"""Compiled kernels: numba's target (`target`, pinned before numba loads), the kernel cache and
warm-up units (`compiled`), the warm-up of the checkers (`warm`) and the kernels a wheel ships
(`ship`)."""
