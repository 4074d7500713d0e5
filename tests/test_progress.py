"""The progress of a run on stderr: every stage in order on a terminal, nothing elsewhere."""

import fcntl
import os
import struct
import sys
import termios
import threading

from undulate.cli import main

#: The stages of a run without --plots (its figures cost a minute of CPU here; "plots"
#: is said just before them, after "writing")
STAGES = ("reading", "preparing", "self-intersections", "frames", "measures", "writing")
END = "<end of run>"


def on_pty(argv):
    """Run the command line with stderr on a pseudo-terminal; return (code, what it showed)."""
    master, slave = os.openpty()
    # a terminal of 24 rows and 80 columns, as a user's (a new one has none: no bar fits)
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    shown = []

    def drain():  # until the end mark: what is still unread when the terminal closes is lost
        while END.encode() not in b"".join(shown):
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the terminal's other end is closed
                return
            if not chunk:
                return
            shown.append(chunk)

    reader = threading.Thread(target=drain)
    reader.start()
    err, old = os.fdopen(slave, "w", buffering=1), sys.stderr
    sys.stderr = err
    try:
        code = main(argv)
    finally:
        sys.stderr = old
        err.write(END)
        err.flush()
        reader.join()
        err.close()
        os.close(master)
    return code, b"".join(shown).decode().split(END)[0]


def test_every_stage_in_order_on_a_terminal(tmp_path, capsys):
    code, shown = on_pty(["fish", "--frames", "2", "--out", str(tmp_path / "o")])
    assert code == 0
    lines = [s.strip() for s in shown.replace("\r", "\n").splitlines() if s.strip()]
    firsts = [next(i for i, s in enumerate(lines) if s.startswith(f"{name}:"))
              for name in STAGES]
    assert firsts == sorted(firsts), lines
    assert "frames: trout length-corrected:" in shown  # the bar, after its stage line
    # the header line is printed before the cycle starts, the table after it
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("trout: 2 frames, ") and out[1].startswith("method")


def test_nothing_when_stderr_is_not_a_terminal(tmp_path, capsys):
    assert main(["fish", "--frames", "2", "--out", str(tmp_path / "o")]) == 0
    assert capsys.readouterr().err == ""
