"""The harness of the hostile-input tests: run a command on built inputs, see what the user sees.

A row (:class:`Case`) builds its inputs in a fresh folder (:class:`Work`), runs the
command line and states what the user must see: the exit status, one line naming the
file, the defect and the fix, no traceback, every file that was there before
byte-identical (unless the row says which files the run may write) and no leftover (no
``.tmp``, no empty folder).  Rows that could hang, read an endless device or need many
gigabytes when the behaviour regresses run in a subprocess with a time limit and a 4 GB
address space limit; the others call :func:`undulate.cli.main` in this process.

:func:`check_row` is the whole assertion of a row; :func:`table` runs rows and returns
what actually happened (exit status and the first line of stderr, or the last line of
a traceback).  The rows live in the ``test_hostile_*.py`` files, one per surface; each
file can be run as a script, ``python tests/test_hostile_inputs.py OUT.md``, to write
its table.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import undulate

TRIANGLES = 2000
#: Seconds a subprocess row may take before it counts as a hang: generous, so that a row
#: that only runs slowly on a loaded machine (rows take seconds) is not taken for one.
TIMEOUT = 600
#: Address-space limit of a subprocess row, in bytes.
MEMORY = 4 * 1024**3
#: The folder that holds the ``undulate`` these tests import (the checkout's ``src``, or the
#: environment's site-packages after a plain ``pip install .``): a subprocess runs the same
#: code, and reuses the kernels it has compiled (numba caches them beside the modules).
PACKAGE_ROOT = Path(undulate.__file__).resolve().parents[1]
_ENTRY = "import sys; from undulate.cli import main; sys.exit(main(sys.argv[1:]))"
_THREADS = {v: "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                             "NUMBA_NUM_THREADS")}


# ------------------------------------------------------------------------ the harness
@dataclass
class Outcome:
    """What a command did: exit status (int, ``"hang"``, ``"signal N"`` or ``"traceback"``)."""

    code: object
    stderr: str
    stdout: str = ""

    @property
    def traceback(self) -> bool:
        return self.code == "traceback" or "Traceback (most recent call last)" in self.stderr

    def first_line(self) -> str:
        """First line of stderr, or the last line of a traceback."""
        lines = [s for s in self.stderr.splitlines() if s.strip()]
        if self.traceback:
            tail = [s for s in lines if not s.startswith(" ")]
            return tail[-1] if tail else "(traceback)"
        return lines[0] if lines else "(nothing)"


def _limits():  # runs in the child before exec
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))
    os.setsid()


def _env(extra: dict | None = None) -> dict:
    env = dict(os.environ, **_THREADS)
    env["PYTHONPATH"] = str(PACKAGE_ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra or {})
    return env


def spawn(argv, cwd, *, env=None, stdout=subprocess.PIPE) -> subprocess.Popen:
    """Start ``undulate argv`` in a subprocess with the time and memory limits."""
    return subprocess.Popen([sys.executable, "-c", _ENTRY, *map(str, argv)], cwd=cwd,
                            env=_env(env), stdout=stdout, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_limits)


def finish(proc: subprocess.Popen, timeout: float | None = None) -> Outcome:
    """Wait for ``proc``; a process still running after ``timeout`` (default :data:`TIMEOUT`)
    is killed as a hang."""
    timeout = TIMEOUT if timeout is None else timeout
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        return Outcome(f"hang (killed after {timeout:g} s)", err or "", out or "")
    code = proc.returncode
    return Outcome(code if code >= 0 else f"signal {-code}", err, out or "")


def run_subprocess(argv, cwd, env=None) -> Outcome:
    """``undulate argv`` in a subprocess."""
    return finish(spawn(argv, cwd, env=env))


def run_inprocess(argv, cwd, env=None) -> Outcome:
    """``undulate.cli.main(argv)`` in this process, in ``cwd``, with ``env`` added."""
    from undulate.cli import main

    err, out = io.StringIO(), io.StringIO()
    saved = {k: os.environ.get(k) for k in (env or {})}
    os.environ.update(env or {})
    try:
        with contextlib.chdir(cwd), contextlib.redirect_stderr(err), \
                contextlib.redirect_stdout(out):
            try:
                code = main([str(a) for a in argv])
            except SystemExit as exc:  # argparse
                code = exc.code
            except BaseException:  # noqa: BLE001 - any escape is a traceback for the user
                err.write(traceback.format_exc())
                code = "traceback"
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return Outcome(code, err.getvalue(), out.getvalue())


class Work:
    """The folder of one row, with writers of meshes, configurations and OpenFOAM cases."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.out = self.root / "out"
        self.cwd = self.root
        self.env: dict = {}
        self.log: list[tuple[list, Outcome]] = []
        self.cleanups: list[Callable] = []

    # meshes and configurations
    def trout(self):
        from undulate.body.trout import trout_mesh

        return trout_mesh(triangles=TRIANGLES)

    def mesh(self, name="fish.stl", V=None, F=None) -> Path:
        from undulate.mesh.io.stl import write_stl

        if V is None:
            V, F = self.trout()
        p = self.root / name
        p.parent.mkdir(parents=True, exist_ok=True)
        return write_stl(p, V, F)

    def file(self, name: str, text: str | bytes) -> Path:
        p = self.root / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text)
        return p

    def fish(self, mesh: str | None = "fish.stl", extra: str = "", name: str = "run.toml"):
        """A fish configuration on ``mesh`` (None: the built-in trout) with TOML lines."""
        # the trout's back cannot be told from its belly: its axes are given
        axes = "" if "axial" in extra or "dorsal" in extra else 'axial = "+x"\ndorsal = "+z"\n'
        head = (f'[mesh]\npath = "{mesh}"\n{axes}' if mesh
                else f"[body]\ntriangles = {TRIANGLES}\n")
        return self.file(name, head + extra)

    def swimmer(self, landmarks: str | None = None, parts: str | None = None,
                edit: Callable | None = None, extra: str = "") -> Path:
        """A human configuration on the bundled swimmer, landmarks edited or replaced."""
        from undulate.body.swimmer import bundled_swimmer_dir

        src = bundled_swimmer_dir()
        shutil.copyfile(src / "female_streamline.stl", self.root / "swimmer.stl")
        if landmarks is None:
            data = json.loads((src / "female_streamline.landmarks.json").read_text())
            data.pop("mesh", None)
            if edit is not None:
                edit(data["landmarks"])
            self.file("swimmer.landmarks.json", json.dumps(data, indent=1))
            landmarks = "swimmer.landmarks.json"
        lines = f'[mesh]\npath = "swimmer.stl"\n[body]\nkind = "human"\nlandmarks = "{landmarks}"\n'
        if parts:
            lines += f'parts = "{parts}"\n'
        return self.file("human.toml", lines + extra)

    def run(self, cfg, *extra, out=None) -> list:
        """Command line of a one-frame run of ``cfg``."""
        return ["run", cfg, "--frames", "1", "--self-intersections", "none",
                "--out", self.out if out is None else out, *extra]

    def cli(self, argv) -> Outcome:
        """Run a preparatory command in this process and keep its outcome in :attr:`log`."""
        outcome = run_inprocess(argv, self.cwd, self.env)
        self.log.append((list(argv), outcome))
        return outcome

    def earlier_run(self, folder: Path) -> Path:
        """A genuine earlier undulate run in ``folder`` (built-in trout, one frame)."""
        outcome = self.cli(self.run(self.fish(None, name="earlier.toml"), out=folder))
        assert outcome.code == 0, outcome.stderr
        return folder

    # OpenFOAM
    def foam_case(self, shift=(0.0, 0.0, 0.0), *, patch="fish", n_faces=None) -> Path:
        """A polyMesh whose patch ``patch`` is the built-in trout's surface (moved by ``shift``)."""
        from undulate.body.trout import trout_body

        body = trout_body(triangles=TRIANGLES)
        V, F = body.V + np.asarray(shift), body.F
        case = self.root / "case"
        mesh = case / "constant" / "polyMesh"
        mesh.mkdir(parents=True)
        far = np.array([[2, -1, -1], [2, 1, -1], [2, 1, 1], [2, -1, 1]], float) + shift
        P, n = np.vstack([V, far]), len(V)
        faces = [f"3({a} {b} {c})" for a, b, c in F] + [f"4({n} {n + 1} {n + 2} {n + 3})"]
        nf = len(F) if n_faces is None else n_faces
        head = "FoamFile\n{{\n version 2.0;\n format ascii;\n class {};\n object {};\n}}\n"
        boundary = (f"2\n(\n {patch}\n {{\n type wall;\n nFaces {nf};\n startFace 0;\n }}\n"
                    f" outer\n {{\n type patch;\n nFaces 1;\n startFace {len(F)};\n }}\n)\n")
        pts = "\n".join("({:.17g} {:.17g} {:.17g})".format(*p) for p in P)
        (mesh / "points").write_text(head.format("vectorField", "points")
                                     + f"{len(P)}\n(\n{pts}\n)\n")
        (mesh / "faces").write_text(head.format("faceList", "faces")
                                    + f"{len(faces)}\n(\n" + "\n".join(faces) + "\n)\n")
        (mesh / "boundary").write_text(head.format("polyBoundaryMesh", "boundary") + boundary)
        self.fish(None, name="foam.toml")
        return case

    def foam(self, case, patch="fish", *extra) -> list:
        return ["foam", "--case", case, "--patch", patch, "--config", self.root / "foam.toml",
                "--frames", "8", *extra]


@dataclass(frozen=True)
class Case:
    """One hostile input and the answer the user must get.

    Attributes
    ----------
    id, title : str
        Short name, and what is wrong in words.
    build : callable
        ``build(work) -> (argv, named)``: writes the inputs under ``work.root`` (and may
        run preparatory commands with ``work.cli``); returns the command line and the
        file the message must name (None if none).
    code : int or tuple of int
        Exit status the user must get.
    fragment : str
        Lower-case text the message (first stderr line) must contain ("" for a clean run).
    may_change : tuple of str
        Paths (relative to the row's folder) this run may write, replace or remove,
        with everything under them; everything else must stay byte-identical.
    mode : str
        ``"inprocess"``, ``"subprocess"`` or the name of a driver in :data:`DRIVERS`.
    check : callable, optional
        ``check(work, outcome)``: further assertions on the result.
    root_only : bool
        Needs root (mounts a file system or marks a folder immutable).
    """

    id: str
    title: str
    build: Callable
    code: object
    fragment: str
    may_change: tuple = ()
    mode: str = "inprocess"
    check: Callable | None = None
    root_only: bool = False
    extra: dict = field(default_factory=dict)


# ------------------------------------------------------------------------ drivers
def _drive_closed_pipe(case, w, argv):
    proc = spawn(argv, w.cwd)
    proc.stdout.close()  # the reader has gone, as `| head -0` would
    return finish(proc)


def _drive_sigterm(case, w, argv):
    proc = spawn(argv, w.cwd, stdout=subprocess.DEVNULL)
    frames = w.out / "frames"
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline and proc.poll() is None:
        if frames.is_dir() and len(list(frames.glob("frame_*.stl"))) >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    return finish(proc)


def _drive_concurrent(case, w, argv):
    outcomes = []
    for _ in range(2):  # two rounds of two: each start is a few seconds of imports
        procs = [spawn(argv, w.cwd, stdout=subprocess.DEVNULL) for _ in range(2)]
        outcomes += [finish(p) for p in procs]
    codes = [o.code for o in outcomes]
    # each run either replaces the folder (0) or is refused at once because the other
    # holds it (9, "another undulate run"); nothing else, no traceback
    bad = [o for o in outcomes if o.traceback or o.code not in (0, 9)
           or (o.code == 9 and "another undulate run" not in o.stderr)]
    if bad:
        return Outcome(bad[0].code, bad[0].stderr, f"codes {codes}")
    if 0 not in codes:
        return Outcome(9, outcomes[0].stderr, f"codes {codes}")
    return Outcome(0, "", f"codes {codes}")


DRIVERS = {"closed-pipe": _drive_closed_pipe, "sigterm": _drive_sigterm,
           "concurrent": _drive_concurrent}


# ------------------------------------------------------------------------ running a row
def snapshot(root: Path) -> dict[str, str]:
    """Every entry under ``root``: files by content hash, folders, links by target."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        if p.is_symlink():
            out[rel] = "link -> " + os.readlink(p)
        elif p.is_dir():
            out[rel] = "folder"
        elif p.is_file():
            out[rel] = file_identity(p)
        else:
            out[rel] = "special"
    return out


#: Files larger than this are identified without reading them whole (a sparse 3 GiB
#: force.dat took a minute to hash twice): by size, modification time, inode and the hash
#: of the first and last MiB. Any write through the file's name changes the time.
WHOLE_HASH_BYTES = 64 * 1024**2


def file_identity(p: Path) -> str:
    """The content hash of ``p``, or for a large file its size, time, inode and ends."""
    st = p.stat()
    if st.st_size <= WHOLE_HASH_BYTES:
        return hashlib.sha256(p.read_bytes()).hexdigest()
    h = hashlib.sha256()
    with open(p, "rb") as fh:
        h.update(fh.read(1024**2))
        fh.seek(-1024**2, os.SEEK_END)
        h.update(fh.read())
    return f"{st.st_size} bytes, mtime {st.st_mtime_ns}, inode {st.st_ino}, ends {h.hexdigest()}"


def _allowed(rel: str, prefixes) -> bool:
    """Whether ``rel`` is one of ``prefixes`` or lies under one of them."""
    return any(rel == p or rel.startswith(p + "/") for p in prefixes)


def execute(case: Case, root: Path, drivers=None) -> tuple[Work, Outcome, object, dict, dict]:
    """Build and run one row under ``root``; return the work, outcome, named file, snapshots."""
    w = Work(root)
    w.extra_state = None
    try:
        argv, named = case.build(w)
        before = snapshot(root)
        if case.mode == "inprocess":
            outcome = run_inprocess(argv, w.cwd, w.env)
        elif case.mode == "subprocess":
            outcome = run_subprocess(argv, w.cwd, w.env)
        else:
            outcome = {**DRIVERS, **(drivers or {})}[case.mode](case, w, argv)
        after = snapshot(root)
    except BaseException:
        for fn in reversed(w.cleanups):
            fn()
        raise
    w.finish = lambda: [fn() for fn in reversed(w.cleanups)]
    return w, outcome, named, before, after


def is_root() -> bool:
    return hasattr(os, "geteuid") and os.geteuid() == 0


def check_row(case: Case, root: Path, drivers=None) -> None:
    """Run ``case`` in the fresh folder ``root`` and assert everything the user must see."""
    w, outcome, named, before, after = execute(case, root, drivers)
    try:
        codes = case.code if isinstance(case.code, tuple) else (case.code,)
        assert outcome.code in codes, outcome.stderr
        assert not outcome.traceback, outcome.stderr
        lines = [s for s in outcome.stderr.splitlines() if s.strip()]
        if case.fragment:
            assert len(lines) == 1, outcome.stderr
            assert case.fragment.lower() in lines[0].lower(), lines[0]
            if outcome.code not in (0, 10, 141, 143):
                assert lines[0].startswith("undulate: error: "), lines[0]
        elif outcome.code in (0, 141):
            assert lines == [], outcome.stderr
        if named is not None:
            assert str(named) in outcome.stderr, outcome.stderr
        changed = {k for k in set(before) | set(after) if before.get(k) != after.get(k)}
        unexpected = sorted(k for k in changed if not _allowed(k, case.may_change))
        assert unexpected == [], unexpected  # inputs intact, nothing (half-)written elsewhere
        assert not [k for k in after if k.endswith(".tmp")]
        if case.check is not None:
            case.check(w, outcome)
    finally:
        w.finish()


# ------------------------------------------------------------------------ the table
def _damage(case: Case, before: dict, after: dict) -> list[str]:
    """Entries lost, changed or left behind outside what the row may change."""
    out = []
    for label, names in (
        ("lost", [k for k in before if k not in after]),
        ("changed", [k for k in before if k in after and before[k] != after[k]]),
        ("left behind", [k for k in after if k not in before]),
    ):
        names = sorted(k for k in names if not _allowed(k, case.may_change))
        if names:
            shown = ", ".join(names[:3]) + (f" (+{len(names) - 3})" if len(names) > 3 else "")
            out.append(f"{label}: {shown}")
    return out


def table(cases, drivers=None) -> str:
    """Markdown table of what every row actually does now."""
    rows = ["| case | command | exit | first line of stderr (or the traceback's last) | "
            "damage |", "|---|---|---|---|---|"]
    for case in cases:
        if case.root_only and not is_root():
            rows.append(f"| `{case.id}` | {case.title} | skipped | needs root | - |")
            continue
        with tempfile.TemporaryDirectory() as d:
            root = Path(d).resolve() / "case"
            root.mkdir()
            cwd = os.getcwd()
            os.chdir(d)
            notes = []
            try:
                w, outcome, _, before, after = execute(case, root, drivers)
                try:
                    notes = _damage(case, before, after)
                    if case.check is not None:
                        try:
                            case.check(w, outcome)
                        except Exception as exc:  # noqa: BLE001 - reported in the table
                            notes.append(f"check failed: {exc}".split("\n")[0][:120])
                finally:
                    w.finish()
            except Exception as exc:  # noqa: BLE001 - a row that cannot even be built
                outcome = Outcome("build failed", f"{type(exc).__name__}: {exc}")
            finally:
                os.chdir(cwd)
            line = outcome.first_line().replace(str(root) + "/", "…/").replace(str(root), "…")
            line = line.replace("|", "\\|")
            if len(line) > 160:
                line = line[:159] + "…"
            code = outcome.code
            if outcome.traceback and code != "traceback":
                code = f"{code} (traceback)"
            note = "; ".join(notes).replace("|", "\\|") or "-"
            print(f"{case.id}: {code}: {line} [{note}]", file=sys.stderr)
            rows.append(f"| `{case.id}` | {case.title} | {code} | `{line}` | {note} |")
    return "\n".join(rows) + "\n"


def write_table(cases, argv, drivers=None) -> None:
    """The script entry of a rows file: its :func:`table` to ``argv[0]``, else to stdout."""
    text = table(cases, drivers)
    if argv:
        Path(argv[0]).write_text(text)
    else:
        sys.stdout.write(text)
