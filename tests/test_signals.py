"""SIGTERM becomes an interrupt inside the block and only there."""

import os
import signal
import time

import pytest

import undulate
from undulate.signals import EXIT_TERMINATED, Terminated, sigterm_as_interrupt


def test_sigterm_raises_terminated_inside_the_block():
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Terminated), sigterm_as_interrupt():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler runs at the next bytecode
    assert signal.getsignal(signal.SIGTERM) is before
    assert issubclass(Terminated, KeyboardInterrupt) and EXIT_TERMINATED == 143


def test_a_held_sigterm_waits_until_it_is_raised():
    from undulate.signals import hold_sigterm, raise_held_sigterm

    with sigterm_as_interrupt():
        with hold_sigterm():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.2)  # the handler ran: nothing raised inside the block
        with pytest.raises(Terminated):
            raise_held_sigterm()
        raise_held_sigterm()  # raised once only


def _python(code: str, tmp_path):
    """Run ``code`` in a fresh interpreter with this checkout's package; its outcome."""
    import subprocess
    import sys
    from pathlib import Path

    src = Path(undulate.__file__).resolve().parents[1]  # the undulate imported here
    env = dict(os.environ, PYTHONPATH=f"{src}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
               NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    script = tmp_path / "script.py"  # a file: numba caches only kernels of files
    script.write_text(code)
    return subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                          text=True, timeout=600, cwd=tmp_path)


def test_inside_exit_at_once_a_sigterm_ends_the_process_quietly(tmp_path):
    done = _python(
        "import os, signal, time\n"
        "from undulate.signals import exit_at_once, sigterm_as_interrupt\n"
        "with sigterm_as_interrupt(), exit_at_once():\n"
        "    print('report so far')\n"
        "    os.kill(os.getpid(), signal.SIGTERM)\n"
        "    time.sleep(30)\n"
        "print('not reached')\n", tmp_path)
    assert done.returncode == EXIT_TERMINATED
    assert done.stderr == "undulate: interrupted\n"
    assert done.stdout == "report so far\n"  # flushed before the exit


def test_inside_exit_at_once_a_held_sigterm_ends_the_process_after_the_hold(tmp_path):
    done = _python(
        "import os, signal\n"
        "from undulate.signals import exit_at_once, hold_sigterm, sigterm_as_interrupt\n"
        "with sigterm_as_interrupt(), exit_at_once():\n"
        "    with hold_sigterm():\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "        open('written', 'w').write('complete')\n"
        "    print('not reached')\n", tmp_path)
    assert done.returncode == EXIT_TERMINATED and "not reached" not in done.stdout
    assert (tmp_path / "written").read_text() == "complete"


def test_a_sigterm_while_numba_compiles_is_raised_when_the_kernel_is_compiled(tmp_path):
    """numba catches an exception raised into its compiler and then fails later with
    "no compiled object yet" (a traceback); the signal waits for the compiler instead."""
    done = _python(
        "import os, signal\n"
        "import numba\n"
        "from numba.core import event\n"
        "from undulate.signals import Terminated, sigterm_as_interrupt\n"
        "class Kill(event.Listener):\n"
        "    def on_start(self, ev):\n"
        "        os.kill(os.getpid(), signal.SIGTERM)  # the signal arrives mid-compilation\n"
        "    def on_end(self, ev):\n"
        "        pass\n"
        "@numba.njit(cache=True)\n"
        "def twice(x):\n"
        "    return 2 * x\n"
        "event.register('numba:compile', Kill())\n"
        "try:\n"
        "    with sigterm_as_interrupt():\n"
        "        twice(21)\n"
        "        print('not stopped')\n"
        "except Terminated:\n"
        "    print('stopped after compiling:', twice(21))\n", tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "stopped after compiling: 42\n"

