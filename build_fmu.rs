//! Packager: builds the cdylib, writes modelDescription.xml from the variable
//! table, and zips `target/fmu/TetheredAerostat.fmu`.
//!
//! `cargo run --release --bin build_fmu` builds the paper's three-tether FMU;
//! `-- --tethers N` the FMU of N tethers (3 to 64), `TetheredAerostatN.fmu`,
//! from the same table and the same library (an instance knows its number of
//! tethers from the GUID it is given);
//! `-- --update-model-description` also rewrites the checked-in
//! `modelDescription/modelDescription.xml` (the paper's).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use tethered_aerostat::fmu::{Variant, model_description};

/// What the command line asks for.
struct Options {
    variant: Variant,
    update_model_description: bool,
}

fn options() -> Result<Options, String> {
    let mut o = Options { variant: Variant::PAPER, update_model_description: false };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--update-model-description" => o.update_model_description = true,
            "--tethers" => {
                let n = args.next().ok_or("--tethers needs a number")?;
                o.variant = Variant::new(n.parse().map_err(|_| format!("--tethers {n}: not a number"))?)?;
            }
            other => return Err(format!("unknown argument {other} (use --tethers N, --update-model-description)")),
        }
    }
    if o.update_model_description && o.variant != Variant::PAPER {
        return Err("--update-model-description writes the paper's three-tether XML; leave out --tethers".into());
    }
    Ok(o)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("build_fmu: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let opts = options()?;
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let xml = model_description::xml(opts.variant);
    if opts.update_model_description {
        let path = manifest.join("modelDescription/modelDescription.xml");
        std::fs::write(&path, &xml).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{}", path.display());
    }

    // Build the shared library with the same profile as this packager.
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let profile_dir = exe.parent().ok_or("no target directory")?.to_path_buf();
    let release = profile_dir.file_name().is_some_and(|n| n == "release");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&manifest).args(["build", "--lib"]);
    if release {
        cmd.arg("--release");
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build --lib failed".into());
    }
    let so = profile_dir.join("libtethered_aerostat.so");
    let target = profile_dir.parent().ok_or("no target directory")?;
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(&out_dir).map_err(|e| e.to_string())?;
    let fmu = out_dir.join(format!("{}.fmu", opts.variant.model_identifier()));
    write_fmu(opts.variant, &fmu, &xml, &so)?;
    println!("{}", fmu.display());
    Ok(())
}

fn write_fmu(variant: Variant, path: &Path, xml: &str, so: &Path) -> Result<(), String> {
    let id = variant.model_identifier();
    let lib = std::fs::read(so).map_err(|e| format!("{}: {e}", so.display()))?;
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(String, Vec<u8>); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes().to_vec()),
        (format!("binaries/linux64/{id}.so"), lib),
        ("documentation/index.html".into(), documentation(variant).into_bytes()),
    ];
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
    let (count, spacing) = (if n == 3 { "three".to_string() } else { n.to_string() }, format!("{:.4}", 360.0 / n as f64).trim_end_matches('0').trim_end_matches('.').to_string());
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
