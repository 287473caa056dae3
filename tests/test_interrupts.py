"""A SIGINT swallowed by a finaliser ("Exception ignored in ...") still stops long loops."""
import os
import signal
import weakref

import pytest

from ridgedyn import interrupts


class _Obj:
    pass


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_sigint_raised_inside_a_finaliser_is_not_lost():
    with interrupts.handle_sigint():
        assert not interrupts.requested()
        obj = _Obj()
        # the signal arrives while a weakref callback runs: Python prints and swallows the exception
        weakref.finalize(obj, os.kill, os.getpid(), signal.SIGINT)
        del obj
        assert interrupts.requested()
        with pytest.raises(KeyboardInterrupt):
            interrupts.check()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_check_is_silent_without_a_signal():
    with interrupts.handle_sigint():
        interrupts.check()
        assert not interrupts.requested()
