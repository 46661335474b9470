"""Thousands of load / instantiate / step / free cycles in one process.

fmpy dlcloses the library after every fmi2FreeInstance; the libraries are linked with
-z nodelete, so code that Rust's thread-local destructors need is never unmapped. Resident
memory may grow while the allocator warms up; after that it must stay flat. The bound: less
than 16 MiB of growth between cycle 200 and cycle 2000 (an instance leaked per cycle would be
several kiB each, a leaked library copy several MiB).
"""

from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave

from conftest import fmu_path


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def test_2000_cycles_without_a_crash_and_with_flat_memory():
    path = fmu_path("rcr")
    md = read_model_description(path)
    unzipped = extract(path)
    flow = next(v.valueReference for v in md.modelVariables if v.name == "flow")
    rss = {}
    for cycle in range(2000):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="rcr", instanceName=f"i{cycle}")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.setReal([flow], [1.0])
        fmu.doStep(0.0, 1e-3)
        fmu.terminate()
        fmu.freeInstance()
        if cycle in (200, 1999):
            rss[cycle] = rss_kib()
    growth = rss[1999] - rss[200]
    print(f"resident memory: {rss[200]} KiB at cycle 200, {rss[1999]} KiB at cycle 2000")
    assert growth < 16 * 1024, f"resident memory grew by {growth} KiB over 1800 cycles"
