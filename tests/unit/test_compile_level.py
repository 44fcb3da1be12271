"""softloco's functions compile at their own LLVM optimisation level (softloco._compile_level),
and every other function at Numba's: a user's level is neither changed nor borrowed.

The level is read off the optimised code: at level 0 LLVM keeps Numba's stack slots
(``alloca``) for the locals, from level 1 on they are promoted to registers."""

import numba
import numpy as np
import pytest
from numba.core import config

from softloco import _compile_level


def _summing(module):
    """A fresh (never compiled, never cached) Numba function claiming to live in ``module``:
    the sum of 2 x over a 1-D array."""
    def twice_sum(x):
        total = 0.0
        for i in range(x.shape[0]):
            total += 2.0 * x[i]
        return total
    twice_sum.__module__ = module
    twice_sum.__qualname__ = "twice_sum_" + module.replace(".", "_")
    return numba.njit(twice_sum)


def _calling(module, callee):
    """A fresh Numba function in ``module`` that calls ``callee`` (not inlined)."""
    def calls(x):
        return callee(x) + 1.0
    calls.__module__ = module
    calls.__qualname__ = "calls_" + module.replace(".", "_")
    return numba.njit(calls)


def _stack_slots(function):
    """Number of ``alloca`` in the optimised module of ``function``'s one specialisation."""
    (ir,) = function.inspect_llvm().values()
    return ir.count("alloca")


@pytest.fixture
def user_level_zero(monkeypatch):
    monkeypatch.setattr(config, "OPT", config._OptLevel(0))


def test_softloco_functions_compile_at_their_level(user_level_zero):
    assert _compile_level.LEVEL >= 1
    x = np.arange(4.0)
    user, ours = _summing("user_script"), _summing("softloco.probe")
    assert user(x) == ours(x) == 12.0
    assert _stack_slots(ours) < _stack_slots(user)       # promoted: optimised at LEVEL
    assert config.OPT == 0                               # the user's level, put back


def test_a_user_function_compiled_inside_a_kernel_keeps_the_users_level(user_level_zero):
    x = np.arange(4.0)
    reference = _summing("user_script")
    reference(x)
    inner = _summing("user_script")
    outer = _calling("softloco.probe", inner)
    assert outer(x) == 13.0                              # compiles inner on the way
    assert _stack_slots(inner) == _stack_slots(reference)
    assert config.OPT == 0


def test_the_level_is_put_back_when_a_compilation_fails(user_level_zero):
    def bad(x):
        return x.no_such_attribute
    bad.__module__ = "softloco.probe"
    with pytest.raises(numba.TypingError):
        numba.njit(bad)(1.0)
    assert config.OPT == 0
