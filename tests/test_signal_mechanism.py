"""ridgedyn.interrupts is the one SIGINT/SIGTERM mechanism: CLI, run loop and sweeps all go through it."""
import os
import signal

import pytest

from ridgedyn import interrupts


def test_sigterm_raises_terminated_and_is_recorded():
    with interrupts.handle_signals():
        with pytest.raises(interrupts.Terminated):
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):  # the handler runs at the next bytecode
                pass
        assert interrupts.received() == signal.SIGTERM
        with pytest.raises(interrupts.Terminated):
            interrupts.check()
    assert interrupts.received() is None
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_polling_records_without_raising_and_tells_the_enclosing_block():
    with interrupts.handle_signals():
        with interrupts.polling():
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):
                pass
            assert interrupts.received() == signal.SIGINT   # no KeyboardInterrupt raised here
        assert signal.getsignal(signal.SIGINT) is interrupts._raise_and_record
        with pytest.raises(KeyboardInterrupt):
            interrupts.check()                               # the enclosing block still stops
    assert interrupts.received() is None


def test_polling_alone_forgets_its_signal_afterwards():
    with interrupts.polling():
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(1000):
            pass
        assert interrupts.received() == signal.SIGTERM
    assert interrupts.received() is None                     # a second run in the same process starts clean
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_sigterm_in_a_deferred_block_is_delivered_at_its_end():
    seen = []
    with interrupts.handle_signals():
        with pytest.raises(interrupts.Terminated):
            with interrupts.deferred():
                os.kill(os.getpid(), signal.SIGTERM)
                for _ in range(1000):
                    pass
                seen.append("finished")
    assert seen == ["finished"]


def test_raise_for_maps_signals_to_the_cli_exceptions():
    with pytest.raises(KeyboardInterrupt):
        interrupts.raise_for(signal.SIGINT)
    with pytest.raises(interrupts.Terminated):
        interrupts.raise_for(signal.SIGTERM)


def test_no_other_module_installs_signal_handlers():
    import pathlib

    import ridgedyn
    root = pathlib.Path(ridgedyn.__file__).parent
    offenders = [str(p.relative_to(root)) for p in root.rglob("*.py")
                 if p.name != "interrupts.py" and "signal.signal(" in p.read_text()]
    assert offenders == []


def test_cli_maps_a_run_interrupted_to_the_signal_exit_status(monkeypatch, capsys):
    import importlib

    from ridgedyn.errors import RunInterrupted

    def fake(args):
        raise RunInterrupted(None, signal.SIGTERM, None)

    cli = importlib.import_module("ridgedyn.cli.main")
    parser = cli.build_parser()
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    parser._subparsers._group_actions[0].choices["mesh"].set_defaults(func=fake)
    assert cli.main(["mesh"]) == 143
    assert capsys.readouterr().err.strip() == "terminated (SIGTERM): finished results were kept"
