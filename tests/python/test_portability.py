"""The FMU's Linux binary is portable (issue 17, parts 1 and 2).

- Built against glibc 2.17 (cargo-zigbuild): no versioned symbol newer than
  GLIBC_2.17, read from the ELF's version-needs table by the small parser
  below (and cross-checked with readelf where it exists).
- It links only glibc's own libraries and the loader.
- Its run-time CPU dispatch still picks the best SIMD build the CPU runs,
  watched with gdb on the FMU's own functions while fmpy drives it.
- The packager places Windows and macOS libraries it is given, after checking
  what they are; it refuses anything else.
"""
import json
import os
import pathlib
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zipfile

import pytest

# Long runs (builds, a browser): left out of the quick tier (tests/run_all.sh --quick).
pytestmark = pytest.mark.slow

REPO = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
SO = "binaries/linux64/TetheredAerostat.so"
# glibc's own libraries and the loader; libgcc_s as the host build links it
# (the zig build carries its own unwinder). libpthread and libdl are where
# glibc before 2.34 keeps pthread_key_create, dlsym and the like (empty
# stubs from 2.34 on): a library for glibc 2.17 must name them.
ALLOWED_NEEDED = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "ld-linux-x86-64.so.2", "libpthread.so.0", "libdl.so.2"}


@pytest.fixture(scope="module")
def so_file(fmu_path, tmp_path_factory):
    """The FMU's linux64 library, extracted."""
    out = tmp_path_factory.mktemp("so") / "TetheredAerostat.so"
    with zipfile.ZipFile(fmu_path) as z:
        out.write_bytes(z.read(SO))
    return out


def elf_needs(data):
    """(DT_NEEDED libraries, {library: [version names]}) of a 64-bit little-endian ELF."""
    assert data[:4] == b"\x7fELF" and data[4] == 2 and data[5] == 1, "not a 64-bit little-endian ELF"
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", data, 0x3A)
    sections = []
    for i in range(shnum):
        _name, sh_type, _flags, _addr, off, size, link, _info, _align, entsize = struct.unpack_from(
            "<IIQQQQIIQQ", data, shoff + i * shentsize)
        sections.append((sh_type, off, size, link, entsize))

    def string(strtab, k):
        off = sections[strtab][1] + k
        return data[off:data.index(b"\0", off)].decode()

    needed, versions = [], {}
    for sh_type, off, size, link, _ in sections:
        if sh_type == 6:  # SHT_DYNAMIC: (d_tag, d_val) pairs; DT_NEEDED = 1
            for k in range(0, size, 16):
                tag, val = struct.unpack_from("<qQ", data, off + k)
                if tag == 0:
                    break
                if tag == 1:
                    needed.append(string(link, val))
        if sh_type == 0x6FFFFFFE:  # SHT_GNU_verneed: Elf64_Verneed chain, each with Elf64_Vernaux entries
            p = off
            while True:
                _ver, cnt, file_, aux, nxt = struct.unpack_from("<HHIII", data, p)
                names, a = [], p + aux
                for _ in range(cnt):
                    _hash, _flags, _other, name, anext = struct.unpack_from("<IHHII", data, a)
                    names.append(string(link, name))
                    a += anext
                versions[string(link, file_)] = names
                if nxt == 0:
                    break
                p += nxt
    return needed, versions


def glibc_versions(versions):
    """All GLIBC_x.y[.z] versions named, as tuples."""
    return sorted({tuple(int(n) for n in v[len("GLIBC_"):].split("."))
                   for names in versions.values() for v in names if re.fullmatch(r"GLIBC_\d+(\.\d+)+", v)})


def test_no_glibc_symbol_newer_than_2_17(so_file):
    needed, versions = elf_needs(so_file.read_bytes())
    found = glibc_versions(versions)
    assert found, f"no GLIBC_ versions found at all: {versions}"
    newest = max(found)
    assert newest <= (2, 17), (
        f"the .so needs GLIBC_{'.'.join(map(str, newest))}: was it built without cargo-zigbuild? "
        f"(build_fmu says so on stderr; `.venv/bin/pip install -r requirements.txt` installs it)")
    # The parser agrees with binutils where they are installed.
    if shutil.which("readelf"):
        text = subprocess.run(["readelf", "-V", "-W", str(so_file)], check=True, capture_output=True, text=True).stdout
        theirs = sorted({tuple(int(n) for n in v.split(".")) for v in re.findall(r"Name: GLIBC_(\d+(?:\.\d+)+)", text)})
        assert theirs == found


def test_links_only_glibc_and_the_loader(so_file):
    needed, versions = elf_needs(so_file.read_bytes())
    assert "libc.so.6" in needed
    assert set(needed) <= ALLOWED_NEEDED, f"unexpected libraries: {set(needed) - ALLOWED_NEEDED}"
    assert set(versions) <= set(needed)
    # ldd resolves them all on this machine (and names nothing beyond them).
    if shutil.which("ldd"):
        text = subprocess.run(["ldd", str(so_file)], check=True, capture_output=True, text=True).stdout
        assert "not found" not in text
        libs = {line.split()[0].rsplit("/", 1)[-1] for line in text.splitlines() if line.strip()}
        assert libs - {"linux-vdso.so.1"} <= ALLOWED_NEEDED


def cpu_level():
    """The best build this CPU runs, from the kernel's CPU flags."""
    flags = set()
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("flags"):
            flags = set(line.split(":", 1)[1].split())
            break
    if {"avx2", "fma", "avx512f"} <= flags:
        return "avx512"
    if {"avx2", "fma"} <= flags:
        return "avx2_fma"
    return "baseline"


DRIVER = """
import sys
sys.path.insert(0, {helpers!r})
from fmu_helpers import Aerostat, run
sim = Aerostat(sys.argv[1])
sim.start(wind__onset=0.0)  # gusts from the first step
run(sim, [0.01 * k for k in range(11)])
sim.close()
"""


LEVELS = ["baseline", "avx2_fma", "avx512"]


@pytest.mark.skipif(shutil.which("gdb") is None, reason="needs gdb (.ci/run installs it)")
@pytest.mark.parametrize("cap", [None, "avx2", "baseline"])
def test_cpu_dispatch_picks_the_best_build_the_cpu_runs(fmu_path, tmp_path, cap):
    """Without a cap the best build the CPU runs; TETHERED_AEROSTAT_SIMD=avx2
    (or baseline) keeps the FMU on that build even where the CPU has more."""
    driver = tmp_path / "drive.py"
    driver.write_text(DRIVER.format(helpers=str(HERE)))
    out = tmp_path / "probe.json"
    env = {k: v for k, v in os.environ.items() if k != "TETHERED_AEROSTAT_SIMD"}
    if cap is not None:
        env["TETHERED_AEROSTAT_SIMD"] = cap
    proc = subprocess.run(
        ["gdb", "-batch", "-nx", "-x", str(HERE / "gdb_simd_probe.py"), "--args", sys.executable, str(driver), str(fmu_path)],
        env={**env, "SIMD_PROBE_OUT": str(out)}, capture_output=True, text=True, timeout=600)
    assert out.is_file(), f"gdb wrote no counts:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    probe = json.loads(out.read_text())
    calls, functions = probe["calls"], probe["functions"]
    # Every build is in the library (the AVX-512 one too, whatever this CPU runs).
    assert all(n >= 1 for n in functions.values()), functions
    level = cpu_level()
    if cap is not None:
        level = LEVELS[min(LEVELS.index(level), LEVELS.index({"avx2": "avx2_fma"}.get(cap, cap)))]
    if level == "avx512":
        assert calls["at_level::avx512"] > 0 and calls["eval_avx512"] > 0, calls
        assert calls["at_level::avx2_fma"] == calls["eval_avx2_fma"] == calls["eval_baseline"] == 0, calls
    elif level == "avx2_fma":
        assert calls["at_level::avx2_fma"] > 0 and calls["eval_avx2_fma"] > 0, calls
        assert calls["at_level::avx512"] == calls["eval_avx512"] == calls["eval_baseline"] == 0, calls
    else:
        assert calls["eval_baseline"] > 0, calls
        assert sum(v for k, v in calls.items() if k != "eval_baseline") == 0, calls


@pytest.mark.skipif(shutil.which("objdump") is None, reason="needs objdump (binutils)")
def test_avx512_build_has_512_bit_vectors(so_file):
    """The AVX-512 gust sums use zmm registers (the AVX2 ones only ymm): the
    build survived the zig link even where this CPU cannot run it."""
    syms = subprocess.run(["objdump", "-t", str(so_file)], check=True, capture_output=True, text=True).stdout

    def disassembly(mangled_part):
        (addr, size), = [(int(f[0], 16), int(f[4], 16)) for f in (line.split() for line in syms.splitlines())
                         if len(f) >= 6 and mangled_part in f[-1] and "F" in f[2:4]]
        return subprocess.run(["objdump", "-d", "--no-show-raw-insn", f"--start-address={addr}",
                               f"--stop-address={addr + size}", str(so_file)],
                              check=True, capture_output=True, text=True).stdout

    avx512 = disassembly("8schedule11eval_avx512")
    avx2 = disassembly("8schedule13eval_avx2_fma")
    assert "zmm" in avx512
    assert "zmm" not in avx2 and "ymm" in avx2 and "vfmadd" in avx2


UNWIND_PROBE = """
#[unsafe(no_mangle)]
pub extern "C" fn probe(x: i32) -> i32 {
    std::panic::set_hook(Box::new(|_| {}));
    match std::panic::catch_unwind(|| if x > 0 { panic!("boom") } else { x }) {
        Ok(v) => v,
        Err(_) => -1,
    }
}
"""


def test_zig_link_keeps_panics_catchable(tmp_path):
    """The zig build links no libgcc_s: LLVM's unwinder comes in statically.
    The FMU turns a panic into fmi2Fatal with catch_unwind, and no FMI call
    panics on purpose, so a two-line cdylib linked the same way (cargo-zigbuild,
    glibc 2.17, panic = "unwind") stands in: its caught panic must come back."""
    import ctypes

    zigbuild = shutil.which("cargo-zigbuild") or str(REPO / ".venv" / "bin" / "cargo-zigbuild")
    if not pathlib.Path(zigbuild).is_file():
        pytest.skip("cargo-zigbuild not installed")
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "lib.rs").write_text(UNWIND_PROBE)
    (tmp_path / "Cargo.toml").write_text('[package]\nname = "unwind_probe"\nversion = "0.1.0"\nedition = "2024"\n'
                                         '[lib]\ncrate-type = ["cdylib"]\n[profile.release]\npanic = "unwind"\n')
    env = {**os.environ, "PATH": f"{pathlib.Path(zigbuild).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    subprocess.run([zigbuild, "build", "--release", "--quiet", "--target", "x86_64-unknown-linux-gnu.2.17"],
                   cwd=tmp_path, env=env, check=True, capture_output=True)
    so = tmp_path / "target" / "x86_64-unknown-linux-gnu" / "release" / "libunwind_probe.so"
    needed, versions = elf_needs(so.read_bytes())
    assert "libgcc_s.so.1" not in needed and max(glibc_versions(versions)) <= (2, 17)
    lib = ctypes.CDLL(str(so))
    assert lib.probe(0) == 0
    assert lib.probe(1) == -1


def zig(*args):
    return subprocess.run([sys.executable, "-m", "ziglang", *args], check=True, capture_output=True, text=True,
                          env={**os.environ, "ZIG_GLOBAL_CACHE_DIR": os.environ.get("ZIG_GLOBAL_CACHE_DIR", str(
                              pathlib.Path(tempfile.gettempdir()) / "tethered-aerostat-zig-cache"))})


def build_fmu(*args):
    return subprocess.run(["cargo", "run", "--release", "--quiet", "--bin", "build_fmu", "--", *args],
                          cwd=REPO, capture_output=True, text=True)


@pytest.fixture(scope="module")
def foreign_libraries(tmp_path_factory):
    """A real x86-64 Windows DLL and a real macOS dylib, compiled by zig from a
    two-function C file (stand-ins for the packager's input, never shipped)."""
    pytest.importorskip("ziglang")
    d = tmp_path_factory.mktemp("foreign")
    src = d / "v.c"
    src.write_text('#ifdef _WIN32\nint __stdcall DllMainCRTStartup(void *h, unsigned r, void *p) { return 1; }\n'
                   '__declspec(dllexport)\n#endif\nconst char *fmi2GetVersion(void) { return "2.0"; }\n')
    dll, dylib = d / "tethered_aerostat.dll", d / "libtethered_aerostat.dylib"
    zig("cc", "-target", "x86_64-windows-gnu", "-shared", "-nostdlib", "-o", str(dll), str(src))
    zig("cc", "-target", "aarch64-macos", "-shared", "-nostdlib", "-o", str(dylib), str(src))
    return dll, dylib


def test_packager_places_windows_and_macos_libraries(foreign_libraries, tmp_path):
    dll, dylib = foreign_libraries
    fmu = tmp_path / "all.fmu"
    r = build_fmu("--binary", f"win64={dll}", "--binary", f"darwin64={dylib}", "--out", str(fmu))
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == str(fmu)
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        assert {SO, "binaries/win64/TetheredAerostat.dll", "binaries/darwin64/TetheredAerostat.dylib"} <= names
        assert z.read("binaries/win64/TetheredAerostat.dll") == dll.read_bytes()
        assert z.read("binaries/darwin64/TetheredAerostat.dylib") == dylib.read_bytes()
        assert z.read(SO)[:4] == b"\x7fELF"


@pytest.mark.parametrize("platform,wrong", [("win64", "dylib"), ("darwin64", "dll"), ("win64", "so"), ("darwin64", "text")])
def test_packager_refuses_a_library_of_another_platform(foreign_libraries, so_file, tmp_path, platform, wrong):
    dll, dylib = foreign_libraries
    text = tmp_path / "notes.txt"
    text.write_text("not a library\n")
    given = {"dll": dll, "dylib": dylib, "so": so_file, "text": text}[wrong]
    fmu = tmp_path / "refused.fmu"
    r = build_fmu("--binary", f"{platform}={given}", "--out", str(fmu))
    assert r.returncode != 0
    assert f"--binary {platform}=" in r.stderr and ("not a" in r.stderr or "but not" in r.stderr), r.stderr
    assert not fmu.exists()


@pytest.mark.parametrize("args,message", [
    (["--frobnicate"], "unknown option `--frobnicate`"),
    (["--out"], "--out needs a value"),
    (["--binary", "win32=x.dll"], "unknown platform `win32`"),
    (["--target", "riscv64gc-unknown-linux-gnu"], "has no FMI 2.0 platform folder"),
])
def test_packager_rejects_bad_arguments(args, message):
    r = build_fmu(*args)
    assert r.returncode != 0
    assert message in r.stderr, r.stderr
