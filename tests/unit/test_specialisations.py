"""Fewer compiled specialisations: ``softloco._numba_cache.opaque`` hands a literal flag on as
a plain bool, so the function it is passed to compiles once for True and False."""

import numba

from softloco._numba_cache import opaque


def test_opaque_flags_share_one_specialisation():
    @numba.njit
    def kernel(x, flag):
        return x + 1.0 if flag else x

    @numba.njit
    def literal(x):
        return kernel(x, True) + kernel(x, False)

    @numba.njit
    def plain(x):
        return kernel(x, opaque(True)) + kernel(x, opaque(False))

    assert literal(1.0) == plain(1.0) == 3.0
    assert len(kernel.signatures) == 3          # True, False and, through opaque, bool
    assert str(kernel.signatures[-1][1]) == "bool"
