"""The worker side: one FMU instance that runs case after case.

It imports nothing from this repository (only fmpy, numpy, the standard
library and distributed), so that the sweep can send it by value: the
runner registers this module with cloudpickle's pickle-by-value, so the
worker plugin (FmuPlugin, with the FMU's bytes) and each task carry their
code with them. The scheduler keeps the plugin and hands it to every worker
that joins, a restarted or late one included: no worker ever imports this
file, and remote machines need no copy of the repository.

fmpy's parameter-variation pattern: instantiate once, then for every case
reset(), setupExperiment, set the start values, enter/exit initialisation and
step. An FMU error (fmi2DoStep returning fmi2Discard when the model diverges,
fmi2Error for a bad parameter) becomes the case's recorded error, with the
messages the FMU logged; the instance is then reset for the next case.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import pathlib
import shutil
import socket
import tempfile
import threading
import time
import uuid
from typing import Any

import numpy as np

#: Outputs read at every communication point, in this order.
OUTPUTS = ("error.focal_plane", "error.out_of_plane", "winch1.tension", "winch2.tension", "winch3.tension",
           "winch1.max_tension", "winch2.max_tension", "winch3.max_tension",
           "winch1.min_tension", "winch2.min_tension", "winch3.min_tension",
           "winch1.peak_power", "winch2.peak_power", "winch3.peak_power",
           "aerostat.z", "ground.lowest_point")

#: Result fields a run returns (besides status, error and bookkeeping).
METRICS = ("peak_focal_m", "rms_focal_m", "peak_out_of_plane_m",
           "peak_tension1_n", "peak_tension2_n", "peak_tension3_n",
           "mean_tension1_n", "mean_tension2_n", "mean_tension3_n",
           # Over every integrator stage of every step after the onset (the
           # FMU's per-step extremes): the highest and lowest tension anywhere
           # in the tethers, the winches' peak power, the aerostat's altitude
           # loss from its start and the lowest point of any node.
           "max_tension_anywhere_n", "min_tension_anywhere_n", "peak_winch_power_kw",
           "aerostat_altitude_loss_m", "lowest_point_m")


def file_sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


#: Prefix of the directories a runner unpacks the FMU into (the pid of its process follows, so a
#: later run can remove those of processes that were killed: see runner.prune_stale_dirs).
UNZIP_PREFIX = "aerostat_fmu_"

def _process_state():
    """What one process shares between all FMU instances: fmpy's native logger proxy (which formats
    the printf-style message) keeps ONE Python callback per process, so every instance shares one
    callback, which routes each message to the instance that sent it by its instance name (`sinks`).
    Kept in sys.modules, not in this module's globals: this module is pickled by value, and a copy
    of its globals per plugin or task would split (and try to pickle) that state."""
    import sys
    import types

    st = sys.modules.get("_aerostat_sweep_process_state")
    if st is None:
        st = types.ModuleType("_aerostat_sweep_process_state")
        st.sinks = {}
        st.logger = None
        sys.modules[st.__name__] = st
    return st


def _dispatching_logger():
    st = _process_state()
    if st.logger is None:
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE

        sinks = st.sinks

        def logger(env, name, status, category, message):
            sink = sinks.get(name)
            if sink is not None:
                sink.append((int(status), (category or b"").decode(errors="replace"),
                             (message or b"").decode(errors="replace")))

        st.logger = fmi2CallbackLoggerTYPE(logger)
    return st.logger


class FmuCaseRunner:
    """One FMU2Slave, instantiated once and reused through fmi2Reset."""

    def __init__(self, fmu_path, instance_name: str = "sweep", workdir=None):
        from fmpy import extract, read_model_description

        self.fmu_path = str(fmu_path)
        self.md = read_model_description(self.fmu_path)
        self.unzip_dir = tempfile.mkdtemp(prefix=f"{UNZIP_PREFIX}{os.getpid()}_", dir=workdir)
        try:
            extract(self.fmu_path, unzipdir=self.unzip_dir)
        except BaseException:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
            raise
        self.variables = {v.name: v for v in self.md.modelVariables}
        # Unique in this process: the logger routes messages by it.
        self.instance_name = f"{instance_name}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        self.messages: list[tuple[int, str, str]] = []
        self.runs = 0
        self.slave = None
        try:
            self._instantiate()
        except BaseException:
            self.close()
            raise

    # -- instance life cycle -------------------------------------------------

    def _instantiate(self) -> None:
        from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, free)

        cb = fmi2CallbackFunctions()
        cb.logger = _dispatching_logger()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:  # fmpy's native proxy formats the printf-style message before Python sees it
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(ctypes.byref(cb))
        except Exception:  # pragma: no cover - the proxy ships with fmpy on all its platforms
            pass
        _process_state().sinks[self.instance_name.encode()] = self.messages
        self.slave = FMU2Slave(guid=self.md.guid, modelIdentifier=self.md.coSimulation.modelIdentifier,
                               unzipDirectory=self.unzip_dir, instanceName=self.instance_name)
        self.slave.instantiate(callbacks=cb)
        self.fresh = True
        from fmpy.fmi2 import fmi2Real, fmi2ValueReference
        self._vr_out = (fmi2ValueReference * len(OUTPUTS))(*(self.variables[n].valueReference for n in OUTPUTS))
        self._out = (fmi2Real * len(OUTPUTS))()
        self._out_np = np.ctypeslib.as_array(self._out)

    def _reinstantiate(self) -> None:
        try:
            self.slave.fmi2FreeInstance(self.slave.component)
        except Exception:
            pass
        self._instantiate()

    def close(self) -> None:
        if self.slave is not None:
            try:
                self.slave.terminate()
            except Exception:
                pass
            try:
                self.slave.freeInstance()
            except Exception:
                pass
            self.slave = None
        _process_state().sinks.pop(self.instance_name.encode(), None)
        shutil.rmtree(self.unzip_dir, ignore_errors=True)

    # -- one case -------------------------------------------------------------

    def _set(self, settings: dict[str, Any]) -> None:
        by_type: dict[str, tuple[list, list]] = {}
        for name, value in settings.items():
            v = self.variables.get(name)
            if v is None:
                raise KeyError(f"the FMU has no variable '{name}'")
            vrs, vals = by_type.setdefault(v.type, ([], []))
            vrs.append(v.valueReference)
            vals.append(value)
        s = self.slave
        for typ, (vrs, vals) in by_type.items():
            if typ == "Real":
                s.setReal(vrs, [float(x) for x in vals])
            elif typ == "Integer":
                s.setInteger(vrs, [int(x) for x in vals])
            elif typ == "Boolean":
                s.setBoolean(vrs, [bool(x) for x in vals])
            else:
                raise TypeError(f"cannot set {typ} variables")

    def run(self, task: dict[str, Any]) -> dict[str, Any]:
        """Runs one case; never raises for an FMU or parameter error (it is recorded)."""
        t0 = time.perf_counter()
        self.runs += 1
        self.messages.clear()
        duration, step, onset = float(task["duration_s"]), float(task["step_s"]), float(task["onset_s"])
        n = int(round(duration / step))
        result: dict[str, Any] = {"case_id": task["case_id"], "status": "ok", "error": "", "t_end_s": 0.0}
        result.update({m: None for m in METRICS})
        s = self.slave
        t = 0.0
        try:
            if not self.fresh:
                try:
                    s.reset()
                except Exception:  # e.g. a fatal state: start over with a new instance
                    self._reinstantiate()
                    s = self.slave
            self.fresh = False
            s.setupExperiment(startTime=0.0, stopTime=n * step)
            self._set(task["settings"])
            s.enterInitializationMode()
            s.exitInitializationMode()
            buf = np.empty((n + 1, len(OUTPUTS)))
            get_real, do_step, comp, vr, out = s.fmi2GetReal, s.fmi2DoStep, s.component, self._vr_out, self._out
            k = len(OUTPUTS)
            get_real(comp, vr, k, out)
            buf[0] = self._out_np
            for i in range(1, n + 1):
                do_step(comp, t, step, 1)
                t = i * step
                get_real(comp, vr, k, out)
                buf[i] = self._out_np
            result["t_end_s"] = t
            if task.get("timeseries"):
                result["timeseries"] = buf
            after = buf[np.arange(n + 1) * step >= onset - 1e-9 * max(1.0, onset)]
            if len(after) == 0:
                raise ValueError(f"no communication point at or after the wind onset {onset} s")
            focal, oop, tension = after[:, 0], after[:, 1], after[:, 2:5]
            result.update({
                "peak_focal_m": float(focal.max()),
                "rms_focal_m": float(np.sqrt(np.mean(focal * focal))),
                "peak_out_of_plane_m": float(np.abs(oop).max()),
                **{f"peak_tension{j + 1}_n": float(tension[:, j].max()) for j in range(3)},
                **{f"mean_tension{j + 1}_n": float(tension[:, j].mean()) for j in range(3)},
                "max_tension_anywhere_n": float(after[:, 5:8].max()),
                "min_tension_anywhere_n": float(after[:, 8:11].min()),
                "peak_winch_power_kw": float(after[:, 11:14].max()),
                "aerostat_altitude_loss_m": float(buf[0, 14] - after[:, 14].min()),
                "lowest_point_m": float(after[:, 15].min()),
            })
        except Exception as e:  # the FMU said no (FMICallException) or the settings were bad
            result["status"] = "failed"
            fmu_msgs = [m for (st, _c, m) in self.messages if st >= 1]
            result["t_end_s"] = self._last_successful_time(t)
            # The FMU logs the same diagnosis under two categories: keep one copy.
            text = " | ".join(dict.fromkeys(fmu_msgs))
            result["error"] = f"{text} [{type(e).__name__}: {e}]" if text else f"{type(e).__name__}: {e}"
        result["wall_s"] = time.perf_counter() - t0
        result["worker"] = f"{socket.gethostname()}:{os.getpid()}"
        result["instance_runs"] = self.runs
        return result

    def _last_successful_time(self, fallback: float) -> float:
        try:
            from fmpy.fmi2 import fmi2LastSuccessfulTime
            return float(self.slave.getRealStatus(fmi2LastSuccessfulTime))
        except Exception:
            return fallback


# -- Dask -------------------------------------------------------------------------

try:
    from distributed import WorkerPlugin as _WorkerPlugin
except ImportError:  # pragma: no cover - the serial runner needs no Dask
    _WorkerPlugin = object


class FmuPlugin(_WorkerPlugin):
    """Ships the FMU to every worker and keeps one FmuCaseRunner per worker
    thread (an FMU instance is not for concurrent calls; instances are
    independent, so threads each get their own)."""

    def __init__(self, fmu_bytes: bytes, sha256: str, name: str):
        self.fmu_bytes = fmu_bytes
        self.sha256 = sha256
        self.name = name

    def setup(self, worker=None):
        # The worker's own directory: Dask removes it with the worker (and a dead worker's at the next
        # start), so neither the FMU copy nor its unpacked binaries outlive it.
        base = pathlib.Path(getattr(worker, "local_directory", None) or tempfile.gettempdir())
        self.base = base
        self.path = base / f"{self.name}-{self.sha256[:12]}.fmu"
        tmp = self.path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(self.fmu_bytes)
        os.replace(tmp, self.path)
        self.worker_name = str(getattr(worker, "name", os.getpid()))
        self._local = threading.local()
        self._runners: list[FmuCaseRunner] = []
        self._lock = threading.Lock()

    def runner(self) -> FmuCaseRunner:
        r = getattr(self._local, "runner", None)
        if r is None:
            r = FmuCaseRunner(self.path, instance_name=f"sweep-{self.worker_name}-{threading.get_ident()}",
                              workdir=self.base)
            self._local.runner = r
            with self._lock:
                self._runners.append(r)
        return r

    def teardown(self, worker=None):
        for r in getattr(self, "_runners", []):
            r.close()
        self._runners = []
        try:
            os.remove(self.path)
        except (AttributeError, OSError):
            pass


def run_case_on_worker(task: dict[str, Any], plugin: str) -> dict[str, Any]:
    """The Dask task: runs one case on this worker's FMU instance."""
    from distributed import get_worker

    return get_worker().plugins[plugin].runner().run(task)
