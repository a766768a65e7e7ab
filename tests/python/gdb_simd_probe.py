"""gdb script (not a test module): counts which SIMD builds of the FMU run.

Run as `gdb -batch -nx -x gdb_simd_probe.py --args PYTHON DRIVER FMU` with
SIMD_PROBE_OUT=FILE in the environment. It stops once when the FMU's shared
library is loaded, puts a counting breakpoint (which never stops) on every
function of the SIMD builds found in the library's symbol table, lets the
program run to its end, and writes {build: calls} as JSON to FILE, with the
number of functions found per build under "functions".
"""
import json
import os
import re

import gdb  # noqa: F401  (provided by gdb)

# The builds, by the demangled function names of src/fastmath.rs and
# src/wind/schedule.rs (a hash suffix follows each).
PATTERNS = {
    "at_level::avx512": r"tethered_aerostat::fastmath::at_level::avx512::h[0-9a-f]+$",
    "at_level::avx2_fma": r"tethered_aerostat::fastmath::at_level::avx2_fma::h[0-9a-f]+$",
    "eval_avx512": r"tethered_aerostat::wind::schedule::eval_avx512::h[0-9a-f]+$",
    "eval_avx2_fma": r"tethered_aerostat::wind::schedule::eval_avx2_fma::h[0-9a-f]+$",
    "eval_baseline": r"tethered_aerostat::wind::schedule::eval_baseline::h[0-9a-f]+$",
}
counts = {key: 0 for key in PATTERNS}
functions = {key: 0 for key in PATTERNS}


class Counter(gdb.Breakpoint):
    """Counts the calls of one function; never stops."""

    def __init__(self, address, key):
        super().__init__(f"*{address}", internal=True)
        self.key = key

    def stop(self):
        counts[self.key] += 1
        return False


gdb.execute("set confirm off")
gdb.execute("set pagination off")
gdb.execute("catch load TetheredAerostat")
gdb.execute("run")
listing = gdb.execute("info functions tethered_aerostat::", to_string=True)
for line in listing.splitlines():
    m = re.match(r"\s*(0x[0-9a-f]+)\s+(\S+)\s*$", line)
    if not m:
        continue
    for key, pattern in PATTERNS.items():
        if re.match(pattern, m.group(2)):
            Counter(m.group(1), key)
            functions[key] += 1
gdb.execute("delete")  # the load catchpoint (the counters are internal)
gdb.execute("continue")
with open(os.environ["SIMD_PROBE_OUT"], "w") as f:
    json.dump({"calls": counts, "functions": functions}, f)
