//! How the FMU's shared libraries are built, and where they go in the archive.
//!
//! - On Linux x86-64 the cdylib is built against glibc 2.17 (the manylinux2014
//!   baseline) with cargo-zigbuild when it can be found (on PATH or in the
//!   checkout's `.venv/bin`, where `requirements.txt` installs it); otherwise,
//!   or when zig fails, with the host toolchain, and a one-line message says
//!   that the `.so` then needs this machine's glibc.
//! - On Windows or macOS (or with `--target TRIPLE`) cargo builds for that
//!   platform, which needs its Rust standard library (`rustup target add`).
//! - `--binary PLATFORM=FILE` places a library built elsewhere, after checking
//!   that it is a shared library of that platform (ELF, PE or Mach-O, x86-64
//!   or arm64 for Mach-O): a file of another kind is refused, never renamed.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The glibc version the portable Linux build links against.
pub const GLIBC_BASELINE: &str = "2.17";
/// The rustup target of the portable Linux build (zig takes the glibc suffix).
const LINUX_X86_64: &str = "x86_64-unknown-linux-gnu";
/// The library name cargo gives the cdylib (before the platform's prefix and suffix).
const CRATE_LIB: &str = "tethered_aerostat";

/// An FMI 2.0 platform folder under `binaries/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Platform {
    /// `binaries/linux64/<id>.so` (x86-64 ELF).
    Linux64,
    /// `binaries/win64/<id>.dll` (x86-64 PE).
    Win64,
    /// `binaries/darwin64/<id>.dylib` (Mach-O, x86-64 or arm64).
    Darwin64,
}

impl Platform {
    /// The folder name of the FMI 2.0 standard.
    pub fn dir(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    /// The shared-library suffix.
    fn ext(self) -> &'static str {
        match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    /// Where the library of model identifier `id` goes inside the FMU.
    pub fn archive_path(self, id: &str) -> String {
        format!("binaries/{}/{id}.{}", self.dir(), self.ext())
    }

    /// `linux64`, `win64` or `darwin64`.
    pub fn parse(name: &str) -> Result<Platform, String> {
        match name {
            "linux64" => Ok(Platform::Linux64),
            "win64" => Ok(Platform::Win64),
            "darwin64" => Ok(Platform::Darwin64),
            _ => Err(format!("unknown platform `{name}` (linux64, win64 or darwin64)")),
        }
    }

    /// The platform of a Rust target triple (an optional glibc suffix allowed).
    pub fn of_triple(triple: &str) -> Result<Platform, String> {
        let base = strip_glibc_suffix(triple);
        match base {
            "x86_64-unknown-linux-gnu" => Ok(Platform::Linux64),
            "x86_64-pc-windows-msvc" | "x86_64-pc-windows-gnu" | "x86_64-pc-windows-gnullvm" => Ok(Platform::Win64),
            "x86_64-apple-darwin" | "aarch64-apple-darwin" => Ok(Platform::Darwin64),
            _ => Err(format!(
                "target `{triple}` has no FMI 2.0 platform folder here (x86_64 Linux or Windows, x86_64 or aarch64 macOS)"
            )),
        }
    }

    /// The platform this packager runs on, if it is one of the three.
    pub fn host() -> Option<Platform> {
        if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
            Some(Platform::Linux64)
        } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
            Some(Platform::Win64)
        } else if cfg!(target_os = "macos") {
            Some(Platform::Darwin64)
        } else {
            None
        }
    }

    /// The file name cargo gives the cdylib on this platform.
    fn artifact(self) -> String {
        match self {
            Platform::Linux64 => format!("lib{CRATE_LIB}.so"),
            Platform::Win64 => format!("{CRATE_LIB}.dll"),
            Platform::Darwin64 => format!("lib{CRATE_LIB}.dylib"),
        }
    }
}

/// `x86_64-unknown-linux-gnu.2.17` → `x86_64-unknown-linux-gnu` (cargo-zigbuild's glibc suffix).
fn strip_glibc_suffix(triple: &str) -> &str {
    match triple.split_once(".") {
        Some((base, _)) if base.ends_with("-gnu") => base,
        _ => triple,
    }
}

/// One library to place in the FMU.
#[derive(Debug, Clone)]
pub struct Binary {
    /// Its platform folder.
    pub platform: Platform,
    /// The file to copy.
    pub path: PathBuf,
}

/// Where and how this packager's cargo builds.
pub struct BuildContext {
    /// The crate's directory.
    pub manifest: PathBuf,
    /// cargo's target directory (the parent of the profile directory).
    pub target_dir: PathBuf,
    /// `true` for the release profile (the packager's own).
    pub release: bool,
}

impl BuildContext {
    /// The profile's folder name under the target directory.
    fn profile_dir(&self) -> &'static str {
        if self.release { "release" } else { "debug" }
    }

    /// `cargo build --lib` for this profile, in the crate's directory.
    fn cargo_build(&self, program: &OsString) -> Command {
        let mut cmd = Command::new(program);
        cmd.current_dir(&self.manifest).args(["build", "--lib"]);
        if self.release {
            cmd.arg("--release");
        }
        cmd
    }
}

/// How the host library is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinuxBuild {
    /// zig when present, else the host toolchain (with a message).
    Auto,
    /// The host toolchain only (`--host-glibc`).
    HostGlibc,
}

/// Builds the cdylib for the machine this runs on.
pub fn build_host(ctx: &BuildContext, linux: LinuxBuild) -> Result<Binary, String> {
    let platform = Platform::host().ok_or("this packager runs on none of linux64, win64, darwin64: give --target")?;
    if platform == Platform::Linux64 && linux == LinuxBuild::Auto {
        match find_zigbuild(&ctx.manifest) {
            Some(zigbuild) => match build_zig(ctx, &zigbuild, &format!("{LINUX_X86_64}.{GLIBC_BASELINE}")) {
                Ok(b) => return Ok(b),
                Err(e) => eprintln!("build_fmu: {e}; falling back to the host toolchain: {}", host_glibc_note()),
            },
            None => eprintln!(
                "build_fmu: cargo-zigbuild not found (on PATH or in .venv/bin; `pip install -r requirements.txt` installs it): \
                 building with the host toolchain: {}",
                host_glibc_note()
            ),
        }
    } else if platform == Platform::Linux64 {
        eprintln!("build_fmu: --host-glibc: {}", host_glibc_note());
    }
    let status = ctx.cargo_build(&cargo()).status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build --lib failed".into());
    }
    Ok(Binary { platform, path: ctx.target_dir.join(ctx.profile_dir()).join(platform.artifact()) })
}

/// Builds the cdylib for `triple` (`--target`): with cargo-zigbuild for a
/// triple with a glibc suffix (`x86_64-unknown-linux-gnu.2.17`), else with
/// cargo, which needs that target's standard library.
pub fn build_target(ctx: &BuildContext, triple: &str) -> Result<Binary, String> {
    let platform = Platform::of_triple(triple)?;
    if strip_glibc_suffix(triple) != triple {
        let zigbuild = find_zigbuild(&ctx.manifest).ok_or_else(|| format!("--target {triple} needs cargo-zigbuild (pip install -r requirements.txt)"))?;
        return build_zig(ctx, &zigbuild, triple);
    }
    let mut cmd = ctx.cargo_build(&cargo());
    cmd.args(["--target", triple]);
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo build --lib --target {triple} failed (is its standard library installed? `rustup target add {triple}`; \
             cross builds also need that platform's linker)"
        ));
    }
    Ok(Binary { platform, path: ctx.target_dir.join(triple).join(ctx.profile_dir()).join(platform.artifact()) })
}

/// A library built elsewhere (`--binary PLATFORM=FILE`), checked to be one of that platform.
pub fn prebuilt(spec: &str) -> Result<Binary, String> {
    let (name, file) = spec.split_once('=').ok_or_else(|| format!("--binary {spec}: expected PLATFORM=FILE, e.g. win64=tethered_aerostat.dll"))?;
    let platform = Platform::parse(name)?;
    let path = PathBuf::from(file);
    let bytes = std::fs::read(&path).map_err(|e| format!("--binary {spec}: {e}"))?;
    check_format(platform, &bytes).map_err(|e| format!("--binary {spec}: {e}"))?;
    Ok(Binary { platform, path })
}

/// The host toolchain's consequence, for the fallback message.
fn host_glibc_note() -> String {
    match host_glibc_version() {
        Some(v) => format!("this .so is linked against this machine's glibc {v}, so it may need up to that version, not {GLIBC_BASELINE}"),
        None => format!("this .so is linked against this machine's C library, not glibc {GLIBC_BASELINE}"),
    }
}

/// This machine's glibc version, from `getconf GNU_LIBC_VERSION` ("glibc 2.36").
fn host_glibc_version() -> Option<String> {
    let out = Command::new("getconf").arg("GNU_LIBC_VERSION").output().ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    text.trim().strip_prefix("glibc ").map(str::to_owned)
}

/// The cargo that runs this packager (or the one on PATH).
fn cargo() -> OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

/// `cargo-zigbuild` on PATH, else in the checkout's `.venv/bin`.
fn find_zigbuild(manifest: &Path) -> Option<PathBuf> {
    let name = if cfg!(windows) { "cargo-zigbuild.exe" } else { "cargo-zigbuild" };
    let venv = manifest.join(".venv").join(if cfg!(windows) { "Scripts" } else { "bin" });
    std::env::var_os("PATH")
        .into_iter()
        .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .chain(std::iter::once(venv))
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// `cargo zigbuild --lib --target TRIPLE`. The venv's `bin` goes first on
/// PATH, so that cargo-zigbuild finds zig as `python3 -m ziglang` there. The
/// release library is linked with its symbol table (zig's linker would
/// otherwise drop it with the debug info) and then stripped of debug info
/// only, like the host build: crash reports and profilers see function names.
fn build_zig(ctx: &BuildContext, zigbuild: &Path, triple: &str) -> Result<Binary, String> {
    let platform = Platform::of_triple(triple)?;
    let mut cmd = Command::new(zigbuild);
    cmd.current_dir(&ctx.manifest).args(["build", "--lib", "--target", triple]);
    if ctx.release {
        cmd.arg("--release").env("CARGO_PROFILE_RELEASE_STRIP", "none");
    }
    if let Some(bin) = zigbuild.parent() {
        let rest = std::env::var_os("PATH").map(|p| std::env::split_paths(&p).collect::<Vec<_>>()).unwrap_or_default();
        let path = std::env::join_paths(std::iter::once(bin.to_path_buf()).chain(rest)).map_err(|e| e.to_string())?;
        cmd.env("PATH", path);
    }
    let status = cmd.status().map_err(|e| format!("cannot run {}: {e}", zigbuild.display()))?;
    if !status.success() {
        return Err(format!("cargo-zigbuild for {triple} failed ({status})"));
    }
    let built = ctx.target_dir.join(strip_glibc_suffix(triple)).join(ctx.profile_dir()).join(platform.artifact());
    if !ctx.release {
        return Ok(Binary { platform, path: built });
    }
    let stripped = built.with_extension("stripped.so");
    match Command::new("objcopy").arg("--strip-debug").arg(&built).arg(&stripped).status() {
        Ok(s) if s.success() => Ok(Binary { platform, path: stripped }),
        _ => {
            eprintln!("build_fmu: objcopy (binutils) failed or is missing: the .so keeps its debug info (larger, works the same)");
            Ok(Binary { platform, path: built })
        }
    }
}

/// Checks that `bytes` is a shared library of `platform`.
pub fn check_format(platform: Platform, bytes: &[u8]) -> Result<(), String> {
    let u16le = |o: usize| bytes.get(o..o + 2).map(|b| u16::from_le_bytes([b[0], b[1]]));
    let u32le = |o: usize| bytes.get(o..o + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    match platform {
        Platform::Linux64 => {
            if !bytes.starts_with(b"\x7fELF") {
                return Err("not an ELF file (linux64 takes an x86-64 .so)".into());
            }
            // e_ident[EI_CLASS] = 2 (64-bit), [EI_DATA] = 1 (little endian), e_type = ET_DYN, e_machine = x86-64.
            if bytes.get(4) != Some(&2) || bytes.get(5) != Some(&1) || u16le(16) != Some(3) || u16le(18) != Some(62) {
                return Err("an ELF file, but not an x86-64 shared library".into());
            }
        }
        Platform::Win64 => {
            let pe = u32le(0x3c).map(|o| o as usize);
            let ok_pe = bytes.starts_with(b"MZ") && pe.and_then(|o| bytes.get(o..o + 4)) == Some(b"PE\0\0");
            if !ok_pe {
                return Err("not a PE file (win64 takes an x86-64 .dll)".into());
            }
            let o = pe.unwrap_or(0);
            // COFF header: machine 0x8664 (AMD64); characteristics bit IMAGE_FILE_DLL.
            if u16le(o + 4) != Some(0x8664) || u16le(o + 22).is_none_or(|c| c & 0x2000 == 0) {
                return Err("a PE file, but not an x86-64 DLL".into());
            }
        }
        Platform::Darwin64 => {
            const MH_MAGIC_64: u32 = 0xfeed_facf;
            const X86_64: u32 = 0x0100_0007;
            const ARM64: u32 = 0x0100_000c;
            let fat = bytes.get(0..4) == Some(&[0xca, 0xfe, 0xba, 0xbe][..]);
            if fat {
                // Universal binary: big-endian header, every slice x86-64 or arm64 (and no Java class file).
                let n = bytes.get(4..8).map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]])).unwrap_or(0) as usize;
                let cpus: Option<Vec<u32>> =
                    (0..n).map(|i| bytes.get(8 + 20 * i..12 + 20 * i).map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]))).collect();
                if n == 0 || n > 8 || cpus.is_none_or(|c| c.iter().any(|&c| c != X86_64 && c != ARM64)) {
                    return Err("a universal Mach-O file, but not of x86-64/arm64 slices".into());
                }
            } else {
                if u32le(0) != Some(MH_MAGIC_64) {
                    return Err("not a 64-bit Mach-O file (darwin64 takes a .dylib)".into());
                }
                // filetype MH_DYLIB (6) or MH_BUNDLE (8).
                if !matches!(u32le(4), Some(X86_64 | ARM64)) || !matches!(u32le(12), Some(6 | 8)) {
                    return Err("a Mach-O file, but not an x86-64 or arm64 dynamic library".into());
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use tethered_aerostat::fmi2::MODEL_IDENTIFIER;
    use super::*;

    #[test]
    fn triples_map_to_fmi_platform_folders() {
        assert_eq!(Platform::of_triple("x86_64-unknown-linux-gnu.2.17"), Ok(Platform::Linux64));
        assert_eq!(Platform::of_triple("x86_64-pc-windows-msvc"), Ok(Platform::Win64));
        assert_eq!(Platform::of_triple("aarch64-apple-darwin"), Ok(Platform::Darwin64));
        assert!(Platform::of_triple("i686-pc-windows-msvc").is_err());
        assert_eq!(strip_glibc_suffix("x86_64-unknown-linux-gnu.2.17"), "x86_64-unknown-linux-gnu");
        assert_eq!(Platform::Win64.archive_path(MODEL_IDENTIFIER), format!("binaries/win64/{MODEL_IDENTIFIER}.dll"));
        assert_eq!(Platform::Darwin64.archive_path("TetheredAerostat4"), "binaries/darwin64/TetheredAerostat4.dylib");
    }

    #[test]
    fn a_file_of_another_kind_is_refused_with_a_reason() {
        for p in [Platform::Linux64, Platform::Win64, Platform::Darwin64] {
            assert!(check_format(p, b"").is_err());
            assert!(check_format(p, b"#!/bin/sh\necho not a library\n").is_err());
        }
        // A 32-bit ELF header (EI_CLASS 1) is an ELF, but not for linux64.
        let mut elf32 = b"\x7fELF\x01\x01\x01".to_vec();
        elf32.resize(64, 0);
        assert!(check_format(Platform::Linux64, &elf32).unwrap_err().contains("not an x86-64"));
        // This packager's own executable is a library of no other platform.
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        if cfg!(target_os = "linux") {
            assert!(check_format(Platform::Win64, &exe).unwrap_err().contains("not a PE"));
            assert!(check_format(Platform::Darwin64, &exe).unwrap_err().contains("not a 64-bit Mach-O"));
        }
    }
}
