"""``ridgedyn reproduce thesis``: experiments A-F of the thesis, figures, data and a comparison table.

Three parts, each testable alone:

- :mod:`~ridgedyn.apps.reproduce.experiments` runs the cascade and returns data (datasets, arrays,
  summaries, derived numbers);
- :mod:`~ridgedyn.apps.reproduce.verdicts` judges the numbers: pure functions, one per table row;
- :mod:`~ridgedyn.apps.reproduce.report` only formats: table rows, ``thesis_comparison.md``,
  CSV files and figures.

Every parameter point is run twice: thesis-faithful stepping (0.4 um steps, 200 iterations) and
the exact event-driven cascade (80 um of travel, the thesis's intended 200 x 0.4 um). All numbers
in the table are computed; only the thesis's own values (read off its text and figure axes) are
typed in (:mod:`~ridgedyn.apps.reproduce.verdicts` holds them).
"""
from __future__ import annotations

import time

from ridgedyn.apps.reproduce import experiments as X
from ridgedyn.apps.reproduce import report
from ridgedyn.config import Config
from ridgedyn.files import atomic_write, ensure_output_dir, write_json

__all__ = ["reproduce_thesis"]


def reproduce_thesis(out_dir, progress: bool = True) -> dict:
    """Run experiments A-F and write figures (PNG), data (CSV) and ``thesis_comparison.md``.

    Parameters
    ----------
    out_dir : path
        Output folder (created).
    progress : bool
        Print one line per experiment.

    Returns
    -------
    dict
        ``comparison`` (path of the table), ``rows`` (the table rows), ``numbers`` (every value
        in the table, SI), ``elapsed_s``, ``mesh`` (the mesh-study rows).
    """
    out = ensure_output_dir(out_dir)
    R = X.Runner(progress)
    base = Config()

    A = X.experiment_a(R, base)
    report.write_a(out, A)
    write_json(out / "default_summary.json", {"stepping": A["s"], "event": A["s_event"]}, base)
    R.log(f"A default run: stepping lambda {report.fmt(report.um(A['s']['slip_wavelength']))}, "
          f"event {report.fmt(report.um(A['s_event']['slip_wavelength']))}")

    B = X.experiment_b(R, base)
    report.write_b(out, B)
    R.log(f"B normal force: sum at 6 um {B['sums'][-1]:.3f} N")

    C = X.experiment_c(R, base)
    report.write_c(out, C, A["ds"])
    R.log("C done")

    D = X.experiment_d(R, base)
    report.write_d(out, D)

    E = X.experiment_e(R, base, A["ds"])
    report.write_e(out, E)
    R.log("E done")

    F = X.experiment_f(R)
    R.log("F mesh study done")
    report.write_f(out, F)

    rows = report.rows_a(A) + report.rows_b(B) + report.rows_c(C, A["s"]) + report.rows_d(D) + \
        report.rows_e(E) + report.rows_f(F)
    num = {
        "A": {"stepping": A["s"], "event": A["s_event"]},
        "B": dict(sum_at_6um=float(B["sums"][-1]), slope=B["slope"], linearity_error=B["linearity_error"],
                  symmetry_error=B["symmetry_error"], indentation_026N=B["indentation_026N"],
                  indentation_129N=B["indentation_129N"], sum_at_2um=float(B["sums"][2])),
        "C": dict(lambda_vs_mu=C["lambda_vs_mu"], lambda_vs_indentation=C["lambda_vs_indentation"],
                  trend_mu=C["trend_mu"], sum_fn_mean_flat=A["s"]["sum_normal_force_mean"],
                  sum_fn_mean_curved=C["s_curved"]["sum_normal_force_mean"]),
        "D": dict(thickness=D["thickness"], width=D["width"]),
        "E": {k: E[k] for k in ("lambda_before", "lambda_after", "mean_ratio_before", "mean_ratio_after",
                                "mean_dsumfn_before", "mean_dsumfn_after")} | {"summary": E["s"]},
        "F": F["rows"],
    }
    elapsed = time.perf_counter() - R.t0
    path = out / "thesis_comparison.md"
    text = report.comparison_markdown(rows, F["rows"], R.runs, len(R.cache), elapsed)
    atomic_write(path, lambda p: p.write_text(text))
    write_json(out / "thesis_numbers.json", {"numbers": num, "elapsed_s": elapsed}, base)
    R.log(f"wrote {path}")
    return {"comparison": path, "rows": rows, "numbers": num, "elapsed_s": elapsed, "mesh": F["rows"]}
