"""The cache stamp counts the sources that import Numba, and only those: a docstring that
mentions the word does not cost a recompilation of every kernel."""

import pytest

from softloco._numba_cache import _IMPORTS_NUMBA


@pytest.mark.parametrize("source", [
    b"import numba\n",
    b"from numba import njit\n",
    b'"""doc"""\n\n    import numba.core.event as event\n',
    b"x = 1\nfrom numba.extending import overload\n",
])
def test_a_source_importing_numba_counts(source):
    assert _IMPORTS_NUMBA.search(source)


@pytest.mark.parametrize("source", [
    b'"""Compiled by Numba: numba.njit kernels live elsewhere."""\n',
    b"# we import numba lazily elsewhere\nx = 1\n",
    b"import numbat\n",
    b"text = 'from numba import njit'\n",
])
def test_a_source_only_mentioning_numba_does_not_count(source):
    assert not _IMPORTS_NUMBA.search(source)
