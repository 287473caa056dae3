"""Where a compiled JAX program spends its time on the CPU, by source line: XLA's thunks attributed to Python.

XLA's CPU runtime executes a compiled program as a sequence of *thunks* (a fused loop, a matrix product, a
copy, a loop's condition, ...), and ``jax.profiler`` records each one by its HLO instruction name. The
optimised HLO text of the same executable names, for every instruction, the Python stack frame it was traced
from. Joining the two gives, for each source line, how many thunks a call runs and how long they take, so
that a step whose cost is the number of operations it dispatches (many small thunks) can be told from one
whose cost is its arithmetic (a few large ones).

Tracing costs a little per thunk, so small thunks are over-counted in time: read the *counts* as exact and
the times as a profile, against the untraced time of the same call.
"""
from __future__ import annotations

import collections
import glob
import re
import tempfile

import jax

#: opcodes of thunks that only run other thunks (their time is their children's): left out of the totals
CONTAINERS = ("while", "conditional", "call")


def instructions(hlo_text: str) -> dict[str, str]:
    """``{instruction name: opcode}`` of every instruction in an executable's optimised HLO text."""
    return {m[1]: m[2] for m in re.finditer(r"^\s*(?:ROOT )?%(\S+) = (?:\([^=]*\)|\S+) ([\w-]+)\(", hlo_text, re.M)}


def source_map(hlo_text: str) -> dict[str, str]:
    """``{instruction name: "file.py:line function"}`` from an executable's optimised HLO text
    (``compiled.as_text()``), for every instruction that records its stack frame."""
    tables = {"FileNames": {}, "FunctionNames": {}, "FileLocations": {}, "StackFrames": {}}
    section = None
    for line in hlo_text.splitlines():
        if line in tables:
            section = line
            continue
        if not line.strip():
            section = None
            continue
        if section in ("FileNames", "FunctionNames"):
            i, name = line.split(" ", 1)
            tables[section][int(i)] = name.strip().strip('"')
        elif section == "FileLocations":
            m = re.match(r"(\d+) \{file_name_id=(\d+) function_name_id=(\d+) line=(\d+)", line)
            if m:
                tables[section][int(m[1])] = (int(m[2]), int(m[3]), int(m[4]))
        elif section == "StackFrames":
            m = re.match(r"(\d+) \{file_location_id=(\d+)", line)
            if m:
                tables[section][int(m[1])] = int(m[2])
    files, funcs, locs, frames = (tables[k] for k in ("FileNames", "FunctionNames", "FileLocations", "StackFrames"))
    where = {}
    for line in hlo_text.splitlines():
        m = re.match(r"\s*(?:ROOT )?%(\S+) = .*stack_frame_id=(\d+)", line)
        if m and int(m[2]) in frames and frames[int(m[2])] in locs:
            f, fn, ln = locs[frames[int(m[2])]]
            where[m[1]] = f"{files[f].rsplit('/', 1)[-1]}:{ln} {funcs[fn]}"
    return where


def kind(name: str) -> str:
    """The kind of a thunk from its instruction name: ``dot``, ``fusion``, ``copy``, ``reduce`` or the op itself."""
    if name.startswith("dot"):
        return "dot"
    if "reduce" in name:
        return "reduce"
    if "fusion" in name:
        return "fusion"
    return re.sub(r"(^wrapped_)|([.\d]+$)", "", name)


def thunk_events(profile_data, ops: dict[str, str]):
    """``(name, seconds)`` of every run of an instruction of ``ops`` (:func:`instructions`) recorded in a
    ``jax.profiler.ProfileData``, loops and calls left out (:data:`CONTAINERS`): the program's leaf thunks, on
    whichever thread ran them."""
    for plane in profile_data.planes:
        for line in plane.lines:
            for ev in line.events:
                if ops.get(ev.name, "while") not in CONTAINERS:
                    yield ev.name, ev.duration_ns * 1e-9


def attribute(events, where: dict[str, str], calls: int = 1):
    """Thunk counts and traced seconds per call, by source line and by thunk kind.

    Returns ``(by_line, by_kind)``: dicts ``{key: (thunks per call, seconds per call)}``. A thunk whose
    instruction records no frame (a product or a copy the compiler made) is keyed ``"(compiler) <kind>"``.
    """
    by_line = collections.defaultdict(lambda: [0.0, 0.0])
    by_kind = collections.defaultdict(lambda: [0.0, 0.0])
    for name, sec in events:
        for table, key in ((by_line, where.get(name, f"(compiler) {kind(name)}")), (by_kind, kind(name))):
            table[key][0] += 1.0 / calls
            table[key][1] += sec / calls
    return {k: tuple(v) for k, v in by_line.items()}, {k: tuple(v) for k, v in by_kind.items()}


def profile(compiled, args, calls: int = 1):
    """Run ``compiled(*args)`` once under ``jax.profiler`` and attribute its thunks (:func:`attribute`);
    ``calls`` divides the counts and times (the steps of a compiled loop)."""
    with tempfile.TemporaryDirectory() as d:
        with jax.profiler.trace(d):
            jax.block_until_ready(compiled(*args))
        path = glob.glob(f"{d}/**/*.xplane.pb", recursive=True)[0]
        data = jax.profiler.ProfileData.from_file(path)
        text = compiled.as_text()
        events = list(thunk_events(data, instructions(text)))
    return attribute(events, source_map(text), calls)


def table(rows: dict, top: int, label: str) -> list[str]:
    """Markdown rows of the ``top`` largest entries of an :func:`attribute` table, by traced time."""
    total_n = sum(n for n, _ in rows.values())
    total_t = sum(t for _, t in rows.values())
    out = [f"| {label} | thunks | traced us | share |", "|---|---|---|---|"]
    for key, (n, t) in sorted(rows.items(), key=lambda kv: -kv[1][1])[:top]:
        out.append(f"| {key} | {n:.1f} | {t * 1e6:.1f} | {t / total_t:.1%} |")
    out.append(f"| all | {total_n:.1f} | {total_t * 1e6:.1f} | 100% |")
    return out
