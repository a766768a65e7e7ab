"""Replays the cross-check bundle's FMU with fmpy and applies its pass/fail rule.

    python check.py [FMU]      (FMU defaults to the one beside this file)

Reads <model>_in.csv, <model>_ref.csv and <model>_ref.opt from this folder,
simulates with fmpy at the communication step StepSize (inputs interpolated
linearly and held over each step), and checks, for every reference column y
and every reference time,

    |y - y_ref| <= RelTol * (max y_ref - min y_ref) + AbsTol * max |y_ref|

Prints one line per column (worst deviation, bound, the share of the bound
used) and `passed` or `failed`; the exit status is 0 only for `passed`.
Needs fmpy and numpy.
"""
import pathlib
import sys

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file

HERE = pathlib.Path(__file__).resolve().parent
MODEL = "TetheredAerostat"


def load(folder=HERE):
    """(inputs, reference, options) of the bundle in `folder`."""
    folder = pathlib.Path(folder)
    inputs = read_csv(str(folder / f"{MODEL}_in.csv"))
    reference = read_csv(str(folder / f"{MODEL}_ref.csv"))
    opts = read_ref_opt_file(str(folder / f"{MODEL}_ref.opt"))
    return inputs, reference, opts


def replay(fmu, inputs, reference, opts, step=None, input_delay=0.0, start_values=None):
    """Simulates `fmu` over the reference's interval with fmpy; `step` overrides
    StepSize, `input_delay` shifts the inputs later in time (both for tests)."""
    shifted = inputs.copy()
    shifted["time"] = shifted["time"] + input_delay
    return simulate_fmu(
        str(fmu),
        start_time=opts["StartTime"],
        stop_time=opts["StopTime"],
        output_interval=step or opts["StepSize"],
        input=shifted,
        output=list(reference.dtype.names[1:]),
        start_values=start_values or {},
    )


def compare(result, reference, opts):
    """Per column: (name, worst |y - y_ref|, bound) at the reference times."""
    rows = []
    t_ref = reference["time"]
    for name in reference.dtype.names[1:]:
        y_ref = reference[name]
        y = np.interp(t_ref, result["time"], result[name])
        bound = opts["RelTol"] * (y_ref.max() - y_ref.min()) + opts.get("AbsTol", 0.0) * np.abs(y_ref).max()
        rows.append((name, float(np.abs(y - y_ref).max()), float(bound)))
    return rows


def passed(rows, result, opts):
    """The rule: every column within its bound, and the run reached StopTime."""
    reached = np.isclose(result["time"][-1], opts["StopTime"])
    return reached and all(dev <= bound for _, dev, bound in rows)


def main(argv):
    fmu = pathlib.Path(argv[1]) if len(argv) > 1 else HERE / f"{MODEL}.fmu"
    inputs, reference, opts = load()
    result = replay(fmu, inputs, reference, opts)
    rows = compare(result, reference, opts)
    for name, dev, bound in rows:
        print(f"{name:20s} max |y - y_ref| = {dev:.3e}  bound {bound:.3e}  ({100 * dev / bound:.1f} % of it)")
    ok = passed(rows, result, opts)
    print("passed" if ok else "failed")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
