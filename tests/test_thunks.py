"""The thunk profiler of the benchmarks (``benchmarks/_thunks.py``): HLO instructions mapped to the Python lines
they were traced from, and a profiled loop's thunks counted per trip and attributed to those lines."""
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import _thunks  # noqa: E402

HLO = """HloModule m

ENTRY %main (p: f32[4]) -> f32[4] {
  %p = f32[4]{0} parameter(0)
  %fusion.3 = f32[4]{0} fusion(%p), kind=kLoop, calls=%fc, metadata={op_name="jit(f)/sin" stack_frame_id=2}
  %copy.1 = f32[4]{0} copy(%fusion.3)
  ROOT %dot.7 = f32[4]{0} dot(%copy.1, %p), metadata={op_name="jit(f)/dot" stack_frame_id=1}
}

FileNames
1 "/somewhere/ridgedyn/solvers/modal/contact.py"
2 "/else/where/tests/test_x.py"

FunctionNames
1 "solve.<locals>.body"
2 "f"

FileLocations
1 {file_name_id=1 function_name_id=1 line=361 end_line=361 column=1 end_column=9}
2 {file_name_id=2 function_name_id=2 line=12 end_line=12 column=1 end_column=9}

StackFrames
1 {file_location_id=1 parent_frame_id=1}
2 {file_location_id=2 parent_frame_id=1}
"""


def test_instructions_map_to_the_file_line_and_function_of_their_frame():
    where = _thunks.source_map(HLO)
    assert where == {"fusion.3": "test_x.py:12 f", "dot.7": "contact.py:361 solve.<locals>.body"}


def test_thunk_kinds():
    assert [_thunks.kind(n) for n in ("dot.18", "and_reduce_fusion.4", "wrapped_reduce-window.17", "loop_fusion.2",
                                      "copy.36", "wrapped_scatter")] == ["dot", "reduce", "reduce", "fusion", "copy",
                                                                         "scatter"]


def test_the_events_of_a_call_are_counted_per_call_and_keyed_by_line_or_compiler_kind():
    events = [("fusion.3", 2e-6), ("copy.1", 1e-6), ("dot.7", 4e-6), ("fusion.3", 2e-6), ("dot.9", 6e-6)]
    by_line, by_kind = _thunks.attribute(events, _thunks.source_map(HLO), calls=2)
    assert by_line == {"test_x.py:12 f": pytest.approx((1.0, 2e-6)), "(compiler) copy": pytest.approx((0.5, 0.5e-6)),
                       "contact.py:361 solve.<locals>.body": pytest.approx((0.5, 2e-6)),
                       "(compiler) dot": pytest.approx((0.5, 3e-6))}
    assert by_kind == {"fusion": pytest.approx((1.0, 2e-6)), "copy": pytest.approx((0.5, 0.5e-6)),
                       "dot": pytest.approx((1.0, 5e-6))}


def test_the_opcode_of_every_instruction_and_loops_are_containers():
    ops = _thunks.instructions(HLO)
    assert ops == {"p": "parameter", "fusion.3": "fusion", "copy.1": "copy", "dot.7": "dot"}
    assert "while" in _thunks.CONTAINERS


def test_a_profiled_loop_runs_its_body_once_a_trip_and_its_lines_are_this_file():
    trips = 7

    def body(i, x):
        y = jnp.sin(x) * 2.0 + jnp.cos(x) * x     # one fused element-wise loop a trip
        return y / (1.0 + jnp.sum(y * y))

    x = jnp.linspace(0.0, 1.0, 4096)
    compiled = jax.jit(lambda x: jax.lax.fori_loop(0, trips, body, x)).lower(x).compile()
    by_line, by_kind = _thunks.profile(compiled, (x,), calls=trips)
    here = {k: v for k, v in by_line.items() if k.startswith("test_thunks.py:")}
    assert here, by_line
    # every thunk of the body runs once a trip: counts per trip are whole numbers, at least one
    for n, t in by_line.values():
        assert n >= 1.0 / trips and abs(n * trips - round(n * trips)) < 1e-9 and t > 0
    assert any(abs(n - 1.0) < 1e-9 for n, _ in here.values())
    # the fused loops of the body (a trip each) and the buffers copied into the loop once (fewer than one a trip)
    assert by_kind["fusion"][0] >= 1 and abs(by_kind["fusion"][0] - round(by_kind["fusion"][0])) < 1e-9
    assert sum(t for _, t in by_kind.values()) == pytest.approx(sum(t for _, t in by_line.values()))
    rows = _thunks.table(by_line, 3, "line")
    assert rows[0] == "| line | thunks | traced us | share |" and rows[-1].startswith("| all |")
