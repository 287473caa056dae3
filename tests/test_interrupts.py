"""A SIGINT swallowed by a finaliser ("Exception ignored in ...") still stops long loops."""
import os
import signal
import weakref

import pytest

from ridgedyn import interrupts


class _Obj:
    pass


#: the handler the test process started with (``default_int_handler``, or SIG_IGN when the runner was
#: started in the background by a non-interactive shell): every context must restore exactly it
BEFORE = signal.getsignal(signal.SIGINT)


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
    assert signal.getsignal(signal.SIGINT) is BEFORE


def test_check_is_silent_without_a_signal():
    with interrupts.handle_sigint():
        interrupts.check()
        assert not interrupts.requested()


def test_sigint_during_an_atomic_write_is_held_until_the_file_is_in_place(tmp_path):
    from ridgedyn.files import atomic_write

    target = tmp_path / "r.txt"
    seen = []

    def write(p):
        os.kill(os.getpid(), signal.SIGINT)      # arrives mid-write
        seen.append("after-signal")              # ... and the write goes on
        p.write_text("complete")

    with interrupts.handle_sigint():
        with pytest.raises(KeyboardInterrupt):
            atomic_write(target, write)
        assert interrupts.requested()
    assert seen == ["after-signal"] and target.read_text() == "complete"
    assert not list(tmp_path.glob(".*.tmp"))
    assert signal.getsignal(signal.SIGINT) is BEFORE


def test_deferred_is_transparent_without_a_signal_and_when_nested():
    with interrupts.deferred():
        with interrupts.deferred():
            x = 1
    assert x == 1 and signal.getsignal(signal.SIGINT) is BEFORE
