"""Small helpers for driving the aerostat FMU with fmpy's FMU2Slave."""
import shutil
import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class Aerostat:
    """One FMU2Slave instance of the aerostat FMU with name-based access."""

    def __init__(self, fmu_path, instance_name="aerostat", unzip_dir=None):
        self.md = read_model_description(str(fmu_path))
        self._own_dir = unzip_dir is None
        self.unzip_dir = unzip_dir or extract(str(fmu_path), unzipdir=tempfile.mkdtemp())
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.slave.instantiate()

    def vr(self, name):
        return self.vars[name].valueReference

    def set(self, **values):
        """Sets variables by name (dots written as double underscores: wind__speed=8)."""
        for key, value in values.items():
            v = self.vars[key.replace("__", ".")]
            if v.type == "Real":
                self.slave.setReal([v.valueReference], [float(value)])
            elif v.type == "Integer":
                self.slave.setInteger([v.valueReference], [int(value)])
            else:
                self.slave.setBoolean([v.valueReference], [bool(value)])

    def start(self, t0=0.0, **values):
        """setupExperiment, start values, initialization."""
        self.slave.setupExperiment(startTime=t0)
        self.set(**values)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def get(self, *names):
        return self.slave.getReal([self.vr(n) for n in names])

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()
        if self._own_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)


def run(sim, times, outputs=("error.focal_plane",)):
    """Steps `sim` through the communication points `times` (times[0] = start)
    and returns the outputs after each step, as a list of tuples."""
    rows = []
    for t, t_next in zip(times[:-1], times[1:]):
        sim.slave.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        rows.append(tuple(sim.get(*outputs)))
    return rows
