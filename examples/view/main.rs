//! Turns a recording (`src/recording.rs`, e.g. from `examples/record.rs` or
//! the FMU's `viewer.record_file`) into one self-contained HTML page: the
//! recording and three.js inlined, opens from disk with no server.
//!
//! ```text
//! cargo run --release --example view -- RECORDING [-o out/view.html] [--allow-truncated]
//! ```
//!
//! three.js comes from npm, pinned (`THREE_VERSION`, and the tarball's
//! integrity as npm reports it), fetched once with `npm pack` into
//! `target/three-cache/` (or `$TETHERED_AEROSTAT_THREE_CACHE`), never into
//! the source tree. Its ES modules go into the page as `data:` URLs of an
//! import map, so the page needs no server and no network.

use std::path::{Path, PathBuf};
use std::process::Command;
use tethered_aerostat::recording::Recording;

/// The three.js release the page is built and tested with.
const THREE_VERSION: &str = "0.187.0";
/// Integrity of its npm tarball (as `npm pack --json` reports it).
const THREE_INTEGRITY: &str = "sha512-Qiu7R+Cmh8CstZsY1uJOSWnVlfo7ZtNLV7mF8Jltk3LB3AtDu9cRZlcnRKkAk8Y4z6KKw35z7Y7Urd7jWY8etA==";
const TEMPLATE: &str = include_str!("viewer.html");

fn main() {
    if let Err(e) = run() {
        eprintln!("view: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut input = None;
    let mut out = PathBuf::from("out/view.html");
    let mut allow_truncated = false;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "-o" => {
                out = PathBuf::from(args.get(i + 1).ok_or("-o needs a path")?);
                i += 1;
            }
            "--allow-truncated" => allow_truncated = true,
            a if a.starts_with('-') => return Err(format!("unknown option {a}\nusage: view RECORDING [-o out/view.html] [--allow-truncated]")),
            a => input = Some(PathBuf::from(a)),
        }
        i += 1;
    }
    let input = input.ok_or("usage: view RECORDING [-o out/view.html] [--allow-truncated]")?;
    let bytes = std::fs::read(&input).map_err(|e| format!("cannot read '{}': {e}", input.display()))?;
    let rec = Recording::from_bytes(&bytes, allow_truncated).map_err(|e| format!("{e} ('{}'); --allow-truncated keeps the whole frames of a cut-off file", input.display()))?;
    if rec.frames.is_empty() {
        return Err(format!("'{}' has no frames", input.display()));
    }
    let three = three_dir()?;
    let read = |rel: &str| std::fs::read_to_string(three.join(rel)).map_err(|e| format!("three.js cache {}: {rel}: {e}", three.display()));
    // The module build imports its core by a relative path, which a data: URL
    // cannot resolve: it goes through the import map under a bare name.
    let module = read("build/three.module.js")?;
    let relative = "from './three.core.js'";
    if !module.contains(relative) {
        return Err(format!("three.module.js {THREE_VERSION} no longer imports {relative}"));
    }
    let module = module.replace(relative, "from 'three/core'");
    let orbit = read("examples/jsm/controls/OrbitControls.js")?;
    let data_url = |src: &str| format!("data:text/javascript;base64,{}", base64(src.as_bytes()));
    let import_map = serde_json::json!({ "imports": {
        "three/core": data_url(&read("build/three.core.js")?),
        "three": data_url(&module),
        "three/addons/controls/OrbitControls.js": data_url(&orbit),
    }});
    let title = html_escape(&rec.header.title);
    let page = TEMPLATE
        .replace("__TITLE__", &title)
        .replace("__IMPORTMAP__", &import_map.to_string())
        .replace("__RECORDING_B64__", &base64(&bytes));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(&out, page).map_err(|e| format!("cannot write '{}': {e}", out.display()))?;
    summary(&rec);
    println!("{}", out.display());
    Ok(())
}

fn summary(rec: &Recording) {
    let (first, last) = (&rec.frames[0], &rec.frames[rec.frames.len() - 1]);
    let peak = rec.frames.iter().max_by(|a, b| a.focal_plane_error_m.total_cmp(&b.focal_plane_error_m)).unwrap();
    eprintln!(
        "{}: {} frames, t = {:.2}..{:.2} s{}; peak focal-plane error {:.3} m at t = {:.2} s",
        rec.header.title,
        rec.frames.len(),
        first.t,
        last.t,
        if rec.complete { "" } else { " (cut off)" },
        peak.focal_plane_error_m,
        peak.t
    );
}

/// The unpacked three.js package, fetched with npm on first use.
fn three_dir() -> Result<PathBuf, String> {
    let cache = std::env::var_os("TETHERED_AEROSTAT_THREE_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/three-cache"));
    let dir = cache.join(format!("three-{THREE_VERSION}"));
    let package = dir.join("package");
    if package.join("build/three.module.js").is_file() && package.join("examples/jsm/controls/OrbitControls.js").is_file() {
        return Ok(package);
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create the three.js cache {}: {e}", dir.display()))?;
    eprintln!("fetching three@{THREE_VERSION} from npm into {}", dir.display());
    let pack = Command::new("npm")
        .args(["pack", &format!("three@{THREE_VERSION}"), "--json", "--silent", "--pack-destination"])
        .arg(&dir)
        .output()
        .map_err(|e| format!("cannot run npm (needed once, to fetch three.js): {e}"))?;
    if !pack.status.success() {
        return Err(format!("npm pack three@{THREE_VERSION} failed: {}", String::from_utf8_lossy(&pack.stderr)));
    }
    let info: serde_json::Value = serde_json::from_slice(&pack.stdout).map_err(|e| format!("npm pack printed no JSON: {e}"))?;
    let integrity = info[0]["integrity"].as_str().unwrap_or("");
    let file = info[0]["filename"].as_str().ok_or("npm pack named no file")?;
    if integrity != THREE_INTEGRITY {
        return Err(format!("three@{THREE_VERSION} from npm has integrity {integrity}, expected {THREE_INTEGRITY}"));
    }
    let untar = Command::new("tar").arg("xzf").arg(dir.join(file)).arg("-C").arg(&dir).status().map_err(|e| format!("cannot run tar: {e}"))?;
    if !untar.success() {
        return Err(format!("tar could not unpack {}", dir.join(file).display()));
    }
    Ok(package)
}

fn base64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            s.push(if k <= c.len() { A[(n >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    s
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

