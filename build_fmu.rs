//! Packager: builds the cdylib, writes modelDescription.xml from the variable
//! table, and zips `target/fmu/TetheredAerostat.fmu`.
//!
//! `cargo run --release --bin build_fmu` builds the FMU and prints its path on
//! its last line; `-- --help` lists the options. `--tethers N` builds the FMU
//! of N tethers (`TetheredAerostatN.fmu`) from the same table and the same
//! library: an instance knows its number of tethers from the GUID it is given. How the libraries are built
//! and where they go is in `build_fmu/binaries.rs`, the cross-check bundle in
//! `build_fmu/cross_check.rs`.

#[path = "build_fmu/binaries.rs"]
mod binaries;
#[path = "build_fmu/cross_check.rs"]
mod cross_check;

use binaries::{Binary, BuildContext, LinuxBuild};
use std::io::Write;
use std::path::{Path, PathBuf};
use tethered_aerostat::fmu::{Variant, model_description};

const USAGE: &str = "usage: build_fmu [options]
  --tethers N                 the FMU of N tethers (3 to 64; default 3): TetheredAerostatN.fmu
  --update-model-description  also rewrite modelDescription/modelDescription.xml (three tethers)
  --target TRIPLE             build the library for TRIPLE instead of this machine (repeatable),
                              e.g. x86_64-unknown-linux-gnu.2.17 (zig), x86_64-pc-windows-msvc,
                              x86_64-apple-darwin (those need their Rust standard library)
  --binary PLATFORM=FILE      add a library built elsewhere: linux64=*.so, win64=*.dll,
                              darwin64=*.dylib (checked to be one; repeatable)
  --host-glibc                build the Linux library with the host toolchain, not zig
  --out FILE                  write the FMU there (default target/fmu/TetheredAerostat.fmu)
  --cross-check DIR           also write the FMU with reference results in the FMI
                              cross-check layout under DIR (see README)";

/// The command line.
#[derive(Debug, Default)]
struct Args {
    variant: Option<Variant>,
    update_model_description: bool,
    targets: Vec<String>,
    binaries: Vec<String>,
    host_glibc: bool,
    out: Option<PathBuf>,
    cross_check: Option<PathBuf>,
    help: bool,
}

impl Args {
    /// Parses `args` (without the program name); an unknown flag or a missing value is an error.
    fn parse(mut args: impl Iterator<Item = String>) -> Result<Args, String> {
        let mut a = Args::default();
        while let Some(flag) = args.next() {
            let mut value = || args.next().ok_or_else(|| format!("{flag} needs a value\n{USAGE}"));
            match flag.as_str() {
                "--update-model-description" => a.update_model_description = true,
                "--tethers" => {
                    let n = value()?;
                    a.variant = Some(Variant::new(n.parse().map_err(|_| format!("--tethers {n}: not a number\n{USAGE}"))?)?);
                }
                "--target" => a.targets.push(value()?),
                "--binary" => a.binaries.push(value()?),
                "--host-glibc" => a.host_glibc = true,
                "--out" => a.out = Some(value()?.into()),
                "--cross-check" => a.cross_check = Some(value()?.into()),
                "-h" | "--help" => a.help = true,
                _ => return Err(format!("unknown option `{flag}`\n{USAGE}")),
            }
        }
        Ok(a)
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("build_fmu: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args = Args::parse(std::env::args().skip(1))?;
    if args.help {
        println!("{USAGE}");
        return Ok(());
    }
    let variant = args.variant.unwrap_or(Variant::PAPER);
    if variant != Variant::PAPER && (args.update_model_description || args.cross_check.is_some()) {
        return Err("--update-model-description and --cross-check are for the paper's three tethers; leave out --tethers".into());
    }
    let id = variant.model_identifier();
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let xml = model_description::xml(variant);
    if args.update_model_description {
        let path = manifest.join("modelDescription/modelDescription.xml");
        std::fs::write(&path, &xml).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{}", path.display());
    }

    // Build the shared library with the same profile as this packager.
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let profile_dir = exe.parent().ok_or("no target directory")?;
    let release = profile_dir.file_name().is_some_and(|n| n == "release");
    let target_dir = profile_dir.parent().ok_or("no target directory")?.to_path_buf();
    let ctx = BuildContext { manifest, target_dir: target_dir.clone(), release };
    let libs = libraries(&ctx, &args)?;

    let fmu = match &args.out {
        Some(p) => p.clone(),
        None => target_dir.join("fmu").join(format!("{id}.fmu")),
    };
    if let Some(dir) = fmu.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_fmu(variant, &fmu, &xml, &libs)?;
    for b in &libs {
        eprintln!("build_fmu: {} <- {}", b.platform.archive_path(&id), b.path.display());
    }
    match &args.cross_check {
        Some(dir) => {
            let bundled = cross_check::write(dir, &fmu)?;
            println!("{}", cross_check::model_dir(dir).display());
            println!("{}", bundled.display());
        }
        None => println!("{}", fmu.display()),
    }
    Ok(())
}

/// The libraries to place: those of `--target` and `--binary`, or, with
/// neither, this machine's; at most one per platform folder.
fn libraries(ctx: &BuildContext, args: &Args) -> Result<Vec<Binary>, String> {
    let mut libs = Vec::new();
    for t in &args.targets {
        libs.push(binaries::build_target(ctx, t)?);
    }
    for spec in &args.binaries {
        libs.push(binaries::prebuilt(spec)?);
    }
    if args.targets.is_empty() && args.binaries.iter().all(|s| !s.starts_with("linux64=")) {
        let linux = if args.host_glibc { LinuxBuild::HostGlibc } else { LinuxBuild::Auto };
        libs.insert(0, binaries::build_host(ctx, linux)?);
    }
    for (i, b) in libs.iter().enumerate() {
        if libs[..i].iter().any(|a| a.platform == b.platform) {
            return Err(format!("two libraries for binaries/{}", b.platform.dir()));
        }
        let bytes = std::fs::read(&b.path).map_err(|e| format!("{}: {e}", b.path.display()))?;
        binaries::check_format(b.platform, &bytes).map_err(|e| format!("{}: {e}", b.path.display()))?;
    }
    Ok(libs)
}

fn write_fmu(variant: Variant, path: &Path, xml: &str, libs: &[Binary]) -> Result<(), String> {
    let id = variant.model_identifier();
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut entries: Vec<(String, Vec<u8>)> = vec![("modelDescription.xml".into(), xml.as_bytes().to_vec())];
    for b in libs {
        let data = std::fs::read(&b.path).map_err(|e| format!("{}: {e}", b.path.display()))?;
        entries.push((b.platform.archive_path(&id), data));
    }
    entries.push(("documentation/index.html".into(), documentation(variant).into_bytes()));
    for (name, data) in entries {
        zip.start_file(name, opts).map_err(|e| e.to_string())?;
        zip.write_all(&data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// `documentation/index.html`: the model, its variables, the paper's scenarios.
fn documentation(variant: Variant) -> String {
    let id = variant.model_identifier();
    let n = variant.tethers();
    let count = if n == 3 { "three".to_string() } else { n.to_string() };
    let spacing = format!("{:.4}", 360.0 / n as f64).trim_end_matches('0').trim_end_matches('.').to_string();
    let mut rows = String::new();
    for (vr, v) in variant.table().iter().enumerate() {
        rows += &format!(
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{:?}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            quick_xml::escape::escape(v.name),
            v.causality,
            v.variability,
            v.var_type(),
            v.unit.unwrap_or(""),
            v.start_text().unwrap_or_default(),
            quick_xml::escape::escape(v.description)
        );
    }
    format!(
        r#"<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{id}</title></head>
<body>
<h1>{id}: {count}-tethered aerostat of the Large Adaptive Reflector</h1>
<p>The receiver of a large radio telescope is held 500 m up, on a hemisphere above the reflector, by {count}
elastic tethers from ground winches 1200 m from the centre, {spacing}&deg; apart; a leash ties it to a spherical
aerostat overhead (Nahon et al., "Dynamics and control of a novel radio telescope antenna").
Tethers and leash are lumped-mass elements with axial stiffness, internal damping, gravity and
aerodynamic drag (normal and tangential loading functions). The payload and aerostat are spheres with
Reynolds-dependent drag, buoyancy, gravity and added mass. The wind is a power-law mean profile plus
von K&aacute;rm&aacute;n turbulence (sum of 50 sinusoids per component, frozen field, seeded). Each winch may
run the paper's PID loop on the payload-to-winch distance (<code>controller.enabled</code>); its
correction adds to the <code>winchN.payout</code> inputs. The FMU starts from a static equilibrium with the
payload at its desired position; it integrates with the paper's fixed-step RK4 (<code>solver.step</code>),
or with <code>solver.method</code> = 1 (ROS2, linearly implicit) or 2 (RK4(3)), both adaptive to
<code>solver.tolerance</code>, and accepts any communication step. The shortest gust waves are sampled every
<code>turbulence.sample_interval</code> (or more often), longer ones less often, and the gusts follow cubic
pieces in time in between.</p>
<h2>Scenarios of the paper</h2>
<ul>
<li><b>A</b> (the defaults): zenith 0, azimuth 0; still air for 5 s, then 10 m/s toward azimuth 0;
k_p = 5, k_i = 5 1/s, k_d = 2 s. Paper: uncontrolled focal-plane error peaks near 1.5 m, under 5 cm with control.</li>
<li><b>B</b>: <code>payload.zenith</code> = 60; gains lowered to k_p = 1, k_i = 1 1/s, k_d = 4 s. Less damped; control helps less.</li>
</ul>
<h2>Variables</h2>
<table border="1" cellspacing="0" cellpadding="3">
<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>
{rows}</table>
<p>Frame: X toward winch 1, Z up, origin at the reflector centre on the ground.
Focal plane: tangent to the hemisphere at the desired position p_d; <code>error.focal_plane</code> is the
in-plane error magnitude, <code>error.out_of_plane</code> the signed error along p_d/|p_d|.</p>
</body></html>
"#
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Args, String> {
        Args::parse(args.iter().map(|s| s.to_string()))
    }

    #[test]
    fn flags_parse_repeat_and_fail_clearly() {
        let a = parse(&["--binary", "win64=a.dll", "--target", "x86_64-apple-darwin", "--binary", "darwin64=b.dylib", "--out", "x.fmu"]).unwrap();
        assert_eq!(a.binaries, ["win64=a.dll", "darwin64=b.dylib"]);
        assert_eq!(a.targets, ["x86_64-apple-darwin"]);
        assert_eq!(a.out, Some(PathBuf::from("x.fmu")));
        assert!(!a.update_model_description && !a.host_glibc && a.cross_check.is_none());
        assert!(parse(&["--cross-check"]).unwrap_err().starts_with("--cross-check needs a value"));
        assert!(parse(&["--tether", "3"]).unwrap_err().starts_with("unknown option `--tether`"));
        assert!(parse(&["--help"]).unwrap().help);
    }
}
