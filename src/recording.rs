//! Recordings of a run for the 3-D viewer: a compact little-endian binary
//! file, written frame by frame as the run goes and read back whole.
//!
//! The types here know nothing of the simulator: a [`Header`] is plain
//! vectors (node count, the cables' elements as node-index pairs, the bodies,
//! the winches), a [`Frame`] borrows plain slices. Whoever records fills them
//! from what it has (the FMU, the Rust examples).
//!
//! Layout (all little-endian):
//!
//! ```text
//! magic "TAEROREC"            8 bytes
//! version                     u32 (= VERSION)
//! precision                   u8 (4: positions as f32, 8: as f64)
//! title                       u32 byte count, UTF-8
//! nodes                       u32
//! cables                      u32, then per cable:
//!   kind                      u8 (0 tether, 1 leash)
//!   number                    u32 (tether number 0..N, 0 for the leash)
//!   elements                  u32, then per element: node a u32, node b u32
//! bodies                      u32, then per body: kind u8 (0 payload, 1 aerostat), node u32, radius f64 [m]
//! winches                     u32, then per winch: x, y, z f64 [m]
//! hemisphere radius           f64 [m] (centre at the origin)
//! frames, each:
//!   tag "FRAM"                4 bytes
//!   t                         f64 [s]
//!   node positions            3 × nodes × (f32 | f64) [m]
//!   element tensions          elements × f32 [N], the cables' order
//!   desired point             3 × f64 [m]
//!   wind at the payload       3 × f64 [m/s]
//!   focal-plane error         f64 [m]
//!   out-of-plane error        f64 [m]
//! end: tag "END\0", frame count u64
//! ```
//!
//! A file without the end tag was cut off (the writer never finished, e.g. a
//! crash): [`read_recording`] refuses it, [`Recording::from_bytes`] can keep
//! its whole frames.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// First bytes of every recording.
pub const MAGIC: &[u8; 8] = b"TAEROREC";
/// Format version this module writes and reads.
pub const VERSION: u32 = 1;
const FRAME_TAG: &[u8; 4] = b"FRAM";
const END_TAG: &[u8; 4] = b"END\0";

/// What a cable is, for the viewer's labels and colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CableKind {
    /// Ground tether `number` (0-based: winch `number + 1`).
    Tether(u32),
    /// The leash from the payload to the aerostat.
    Leash,
}

/// One cable: its kind and its elements as (node a, node b) pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct CableInfo {
    /// Tether or leash.
    pub kind: CableKind,
    /// End nodes of every element, in order along the cable.
    pub elements: Vec<(usize, usize)>,
}

/// What a sphere is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// The receiver.
    Payload,
    /// The aerostat.
    Aerostat,
}

/// A sphere lumped at a node.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Payload or aerostat.
    pub kind: BodyKind,
    /// Node index.
    pub node: usize,
    /// Sphere radius [m].
    pub radius_m: f64,
}

/// How node positions are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// 4 bytes a coordinate: about 0.1 mm at 1 km, half the size.
    F32,
    /// 8 bytes a coordinate: exact.
    F64,
}

/// Everything that does not change during a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Free text shown by the viewer (scenario name).
    pub title: String,
    /// How the node positions are stored.
    pub precision: Precision,
    /// Number of nodes (every frame has this many positions).
    pub nodes: usize,
    /// The cables (every frame has one tension per element, in this order).
    pub cables: Vec<CableInfo>,
    /// The spheres.
    pub bodies: Vec<Body>,
    /// Ground positions of the winches [m].
    pub winches: Vec<[f64; 3]>,
    /// Hemisphere radius [m].
    pub hemisphere_radius_m: f64,
}

impl Header {
    /// Total number of elements over all cables.
    pub fn elements(&self) -> usize {
        self.cables.iter().map(|c| c.elements.len()).sum()
    }

    /// Bytes of one frame, tag included.
    pub fn frame_bytes(&self) -> usize {
        let p = match self.precision {
            Precision::F32 => 4,
            Precision::F64 => 8,
        };
        4 + 8 + 3 * self.nodes * p + 4 * self.elements() + 8 * 8
    }

    /// Checks the header for what a reader could not make sense of.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.nodes;
        if n == 0 {
            return Err("recording header: no nodes".into());
        }
        for (c, cable) in self.cables.iter().enumerate() {
            if cable.elements.is_empty() {
                return Err(format!("recording header: cable {c} has no elements"));
            }
            if let Some(&(a, b)) = cable.elements.iter().find(|&&(a, b)| a >= n || b >= n) {
                return Err(format!("recording header: cable {c} has an element ({a}, {b}) past the {n} nodes"));
            }
        }
        if let Some(b) = self.bodies.iter().find(|b| b.node >= n) {
            return Err(format!("recording header: a body at node {} past the {n} nodes", b.node));
        }
        if let Some(b) = self.bodies.iter().find(|b| !(b.radius_m.is_finite() && b.radius_m > 0.0)) {
            return Err(format!("recording header: a body radius of {} m", b.radius_m));
        }
        if !(self.hemisphere_radius_m.is_finite() && self.hemisphere_radius_m > 0.0) {
            return Err(format!("recording header: a hemisphere radius of {} m", self.hemisphere_radius_m));
        }
        if self.winches.iter().flatten().any(|v| !v.is_finite()) {
            return Err("recording header: a winch position is not finite".into());
        }
        if self.title.len() > u32::MAX as usize || n > u32::MAX as usize {
            return Err("recording header: too large".into());
        }
        Ok(())
    }

    fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.push(match self.precision {
            Precision::F32 => 4,
            Precision::F64 => 8,
        });
        let u32_ = |b: &mut Vec<u8>, v: usize| b.extend_from_slice(&(v as u32).to_le_bytes());
        u32_(&mut b, self.title.len());
        b.extend_from_slice(self.title.as_bytes());
        u32_(&mut b, self.nodes);
        u32_(&mut b, self.cables.len());
        for c in &self.cables {
            let (kind, number) = match c.kind {
                CableKind::Tether(j) => (0u8, j),
                CableKind::Leash => (1, 0),
            };
            b.push(kind);
            b.extend_from_slice(&number.to_le_bytes());
            u32_(&mut b, c.elements.len());
            for &(a, e) in &c.elements {
                u32_(&mut b, a);
                u32_(&mut b, e);
            }
        }
        u32_(&mut b, self.bodies.len());
        for body in &self.bodies {
            b.push(match body.kind {
                BodyKind::Payload => 0,
                BodyKind::Aerostat => 1,
            });
            u32_(&mut b, body.node);
            b.extend_from_slice(&body.radius_m.to_le_bytes());
        }
        u32_(&mut b, self.winches.len());
        for w in &self.winches {
            for v in w {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b.extend_from_slice(&self.hemisphere_radius_m.to_le_bytes());
        b
    }
}

/// One communication point, borrowed from the recorder's caller.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Time [s].
    pub t: f64,
    /// Every node's position [m] (`Header::nodes` of them).
    pub positions: &'a [[f64; 3]],
    /// Every element's tension [N], cable after cable (`Header::elements()` of them).
    pub tensions: &'a [f64],
    /// Desired payload point p_d [m].
    pub desired_m: [f64; 3],
    /// Wind velocity at the payload, mean and gust [m/s].
    pub wind_m_s: [f64; 3],
    /// Focal-plane (in-plane) error magnitude [m].
    pub focal_plane_error_m: f64,
    /// Out-of-plane error [m].
    pub out_of_plane_error_m: f64,
}

/// Writes a recording frame by frame through a buffer; [`Recorder::finish`]
/// (or dropping it) writes the end tag and flushes.
#[derive(Debug)]
pub struct Recorder {
    out: Option<BufWriter<File>>,
    path: String,
    precision: Precision,
    nodes: usize,
    elements: usize,
    frames: u64,
    last_t: f64,
    failed: Option<String>,
}

impl Recorder {
    /// Creates (or truncates) the file at `path` and writes the header; a path
    /// that cannot be written or a header that makes no sense is an error that
    /// says which and why.
    pub fn create(path: impl AsRef<Path>, header: &Header) -> Result<Recorder, String> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        header.validate()?;
        if shown.is_empty() {
            return Err("recording: the file name is empty".into());
        }
        let file = File::create(path).map_err(|e| format!("recording: cannot create '{shown}': {e}"))?;
        let mut out = BufWriter::with_capacity(64 * 1024, file);
        out.write_all(&header.to_bytes()).map_err(|e| format!("recording: cannot write '{shown}': {e}"))?;
        Ok(Recorder {
            out: Some(out),
            path: shown,
            precision: header.precision,
            nodes: header.nodes,
            elements: header.elements(),
            frames: 0,
            last_t: f64::NEG_INFINITY,
            failed: None,
        })
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The file's path as given.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Appends one frame (no allocation: the values go straight into the
    /// buffer). Errors: wrong counts, a time not after the previous frame's,
    /// a write that failed (then every later call fails too), a finished recorder.
    pub fn push_frame(&mut self, f: &Frame) -> Result<(), String> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if f.positions.len() != self.nodes {
            return Err(format!("recording: a frame with {} node positions, the header has {} nodes", f.positions.len(), self.nodes));
        }
        if f.tensions.len() != self.elements {
            return Err(format!("recording: a frame with {} tensions, the header has {} elements", f.tensions.len(), self.elements));
        }
        if !f.t.is_finite() || f.t <= self.last_t {
            return Err(format!("recording: frame time {} s is not a finite time after the previous one ({} s)", f.t, self.last_t));
        }
        let Some(out) = self.out.as_mut() else { return Err("recording: already finished".into()) };
        let r = write_frame(out, self.precision, f);
        if let Err(e) = r {
            let msg = format!("recording: cannot write '{}': {e}", self.path);
            self.failed = Some(msg.clone());
            return Err(msg);
        }
        self.frames += 1;
        self.last_t = f.t;
        Ok(())
    }

    /// Pushes the buffered frames to the file (the file is still unfinished:
    /// a reader sees it as cut off until [`Recorder::finish`]).
    pub fn flush(&mut self) -> Result<(), String> {
        if let Some(out) = self.out.as_mut() {
            out.flush().map_err(|e| format!("recording: cannot write '{}': {e}", self.path))?;
        }
        Ok(())
    }

    /// Writes the end tag and flushes; later calls do nothing.
    pub fn finish(&mut self) -> Result<(), String> {
        let Some(mut out) = self.out.take() else { return Ok(()) };
        let r = (|| {
            out.write_all(END_TAG)?;
            out.write_all(&self.frames.to_le_bytes())?;
            out.flush()
        })();
        r.map_err(|e| format!("recording: cannot write '{}': {e}", self.path))
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

fn write_frame(out: &mut impl Write, precision: Precision, f: &Frame) -> std::io::Result<()> {
    out.write_all(FRAME_TAG)?;
    out.write_all(&f.t.to_le_bytes())?;
    match precision {
        Precision::F32 => {
            for v in f.positions.iter().flatten() {
                out.write_all(&(*v as f32).to_le_bytes())?;
            }
        }
        Precision::F64 => {
            for v in f.positions.iter().flatten() {
                out.write_all(&v.to_le_bytes())?;
            }
        }
    }
    for v in f.tensions {
        out.write_all(&(*v as f32).to_le_bytes())?;
    }
    for v in f.desired_m.iter().chain(&f.wind_m_s).chain([&f.focal_plane_error_m, &f.out_of_plane_error_m]) {
        out.write_all(&v.to_le_bytes())?;
    }
    Ok(())
}

/// One frame as read back (owned).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedFrame {
    /// Time [s].
    pub t: f64,
    /// Node positions [m] (rounded to f32 if the file stores f32).
    pub positions: Vec<[f64; 3]>,
    /// Element tensions [N] (f32 in the file).
    pub tensions: Vec<f64>,
    /// Desired payload point [m].
    pub desired_m: [f64; 3],
    /// Wind at the payload [m/s].
    pub wind_m_s: [f64; 3],
    /// Focal-plane error [m].
    pub focal_plane_error_m: f64,
    /// Out-of-plane error [m].
    pub out_of_plane_error_m: f64,
}

/// A whole recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The header.
    pub header: Header,
    /// The frames, in time order.
    pub frames: Vec<RecordedFrame>,
    /// Whether the end tag was there (false: the file was cut off and only its
    /// whole frames were kept).
    pub complete: bool,
}

/// Reads the recording at `path`; a file that is not a recording, of another
/// version, or cut off (no end tag, a partial frame) is an error.
pub fn read_recording(path: impl AsRef<Path>) -> Result<Recording, String> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| format!("recording: cannot read '{}': {e}", path.display()))?;
    Recording::from_bytes(&bytes, false).map_err(|e| format!("{e} ('{}')", path.display()))
}

struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if self.b.len() - self.at < n {
            return Err(format!("recording: truncated in the {what} (byte {} of {})", self.at, self.b.len()));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<usize, String> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap()) as usize)
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().unwrap()))
    }
    fn f32(&mut self, what: &str) -> Result<f64, String> {
        Ok(f32::from_le_bytes(self.take(4, what)?.try_into().unwrap()) as f64)
    }
    /// A count of items of at least `min_bytes` each that must fit in what is left.
    fn count(&mut self, min_bytes: usize, what: &str) -> Result<usize, String> {
        let n = self.u32(what)?;
        if n.saturating_mul(min_bytes) > self.b.len() - self.at {
            return Err(format!("recording: truncated or corrupt header ({n} {what} do not fit in the file)"));
        }
        Ok(n)
    }
}

impl Recording {
    /// Parses a recording from memory. With `allow_truncated`, a file without
    /// its end tag keeps its whole frames (`complete` false); without, it is an error.
    pub fn from_bytes(bytes: &[u8], allow_truncated: bool) -> Result<Recording, String> {
        let mut c = Cursor { b: bytes, at: 0 };
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err("recording: not a recording (wrong magic bytes)".into());
        }
        c.at = MAGIC.len();
        let version = c.u32("version")? as u32;
        if version != VERSION {
            return Err(format!("recording: format version {version}, this reader knows version {VERSION}"));
        }
        let precision = match c.u8("precision")? {
            4 => Precision::F32,
            8 => Precision::F64,
            p => return Err(format!("recording: unknown position precision {p}")),
        };
        let title_len = c.count(1, "title bytes")?;
        let title = String::from_utf8(c.take(title_len, "title")?.to_vec()).map_err(|_| "recording: the title is not UTF-8".to_string())?;
        let nodes = c.u32("node count")?;
        let n_cables = c.count(9, "cables")?;
        let mut cables = Vec::with_capacity(n_cables);
        for _ in 0..n_cables {
            let kind = c.u8("cable kind")?;
            let number = c.u32("cable number")? as u32;
            let kind = match kind {
                0 => CableKind::Tether(number),
                1 => CableKind::Leash,
                k => return Err(format!("recording: unknown cable kind {k}")),
            };
            let n = c.count(8, "elements")?;
            let mut elements = Vec::with_capacity(n);
            for _ in 0..n {
                elements.push((c.u32("element")?, c.u32("element")?));
            }
            cables.push(CableInfo { kind, elements });
        }
        let n_bodies = c.count(13, "bodies")?;
        let mut bodies = Vec::with_capacity(n_bodies);
        for _ in 0..n_bodies {
            let kind = match c.u8("body kind")? {
                0 => BodyKind::Payload,
                1 => BodyKind::Aerostat,
                k => return Err(format!("recording: unknown body kind {k}")),
            };
            bodies.push(Body { kind, node: c.u32("body node")?, radius_m: c.f64("body radius")? });
        }
        let n_winches = c.count(24, "winches")?;
        let mut winches = Vec::with_capacity(n_winches);
        for _ in 0..n_winches {
            winches.push([c.f64("winch")?, c.f64("winch")?, c.f64("winch")?]);
        }
        let hemisphere_radius_m = c.f64("hemisphere radius")?;
        let header = Header { title, precision, nodes, cables, bodies, winches, hemisphere_radius_m };
        header.validate()?;

        let size = header.frame_bytes();
        let n_el = header.elements();
        let mut frames = Vec::with_capacity((bytes.len() - c.at) / size);
        loop {
            let left = bytes.len() - c.at;
            if left >= 12 && &bytes[c.at..c.at + 4] == END_TAG {
                c.at += 4;
                let count = u64::from_le_bytes(c.take(8, "end")?.try_into().unwrap());
                if count != frames.len() as u64 {
                    return Err(format!("recording: the end tag counts {count} frames, the file has {}", frames.len()));
                }
                if c.at != bytes.len() {
                    return Err(format!("recording: {} bytes after the end tag", bytes.len() - c.at));
                }
                return Ok(Recording { header, frames, complete: true });
            }
            if left < size {
                if allow_truncated {
                    return Ok(Recording { header, frames, complete: false });
                }
                return Err(format!(
                    "recording: truncated after {} whole frames ({left} bytes left, no end tag): the writer did not finish",
                    frames.len()
                ));
            }
            if &bytes[c.at..c.at + 4] != FRAME_TAG {
                return Err(format!("recording: corrupt at byte {} (frame {} has no frame tag)", c.at, frames.len()));
            }
            c.at += 4;
            let t = c.f64("frame")?;
            let mut positions = Vec::with_capacity(nodes);
            for _ in 0..nodes {
                let mut p = [0.0; 3];
                for v in &mut p {
                    *v = match precision {
                        Precision::F32 => c.f32("frame")?,
                        Precision::F64 => c.f64("frame")?,
                    };
                }
                positions.push(p);
            }
            let mut tensions = Vec::with_capacity(n_el);
            for _ in 0..n_el {
                tensions.push(c.f32("frame")?);
            }
            let mut rest = [0.0; 8];
            for v in &mut rest {
                *v = c.f64("frame")?;
            }
            frames.push(RecordedFrame {
                t,
                positions,
                tensions,
                desired_m: [rest[0], rest[1], rest[2]],
                wind_m_s: [rest[3], rest[4], rest[5]],
                focal_plane_error_m: rest[6],
                out_of_plane_error_m: rest[7],
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(precision: Precision) -> Header {
        Header {
            title: "test ü".into(),
            precision,
            nodes: 4,
            cables: vec![
                CableInfo { kind: CableKind::Tether(0), elements: vec![(3, 1), (1, 0)] },
                CableInfo { kind: CableKind::Leash, elements: vec![(0, 2)] },
            ],
            bodies: vec![Body { kind: BodyKind::Payload, node: 0, radius_m: 3.0 }, Body { kind: BodyKind::Aerostat, node: 2, radius_m: 9.85 }],
            winches: vec![[1200.0, 0.0, 0.0]],
            hemisphere_radius_m: 500.0,
        }
    }

    fn positions(k: usize) -> Vec<[f64; 3]> {
        (0..4).map(|i| [0.1 * k as f64 + i as f64, 1.0 / 3.0 + i as f64, 500.0 + 1e-7 * k as f64]).collect()
    }

    fn write(path: &Path, precision: Precision, frames: usize, finish: bool) {
        let mut r = Recorder::create(path, &header(precision)).unwrap();
        for k in 0..frames {
            let p = positions(k);
            let tensions = [1000.0 + k as f64, 0.0, 35_000.5];
            r.push_frame(&Frame {
                t: 0.01 * k as f64,
                positions: &p,
                tensions: &tensions,
                desired_m: [0.0, 0.0, 500.0],
                wind_m_s: [10.0, -0.5, 0.25 * k as f64],
                focal_plane_error_m: 0.01 * k as f64,
                out_of_plane_error_m: -0.02,
            })
            .unwrap();
        }
        if finish {
            r.finish().unwrap();
        } else {
            r.flush().unwrap();
            std::mem::forget(r); // a crash: no end tag
        }
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("ta_recording_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn round_trip_f64_is_exact_and_f32_rounds_positions_only() {
        for precision in [Precision::F64, Precision::F32] {
            let path = tmp(&format!("rt_{precision:?}.rec"));
            write(&path, precision, 5, true);
            let rec = read_recording(&path).unwrap();
            assert!(rec.complete);
            assert_eq!(rec.header, header(precision));
            assert_eq!(rec.frames.len(), 5);
            let size = std::fs::metadata(&path).unwrap().len() as usize;
            assert_eq!(size, header(precision).to_bytes().len() + 5 * header(precision).frame_bytes() + 12);
            for (k, f) in rec.frames.iter().enumerate() {
                assert_eq!(f.t, 0.01 * k as f64);
                for (got, want) in f.positions.iter().flatten().zip(positions(k).iter().flatten()) {
                    match precision {
                        Precision::F64 => assert_eq!(got, want),
                        Precision::F32 => {
                            assert_eq!(*got, *want as f32 as f64);
                            assert!((got - want).abs() <= 1e-4);
                        }
                    }
                }
                assert_eq!(f.tensions, vec![1000.0 + k as f64, 0.0, 35_000.5]);
                assert_eq!(f.wind_m_s, [10.0, -0.5, 0.25 * k as f64]);
                assert_eq!((f.focal_plane_error_m, f.out_of_plane_error_m), (0.01 * k as f64, -0.02));
            }
        }
    }

    #[test]
    fn drop_finishes_the_file() {
        let path = tmp("drop.rec");
        {
            let mut r = Recorder::create(&path, &header(Precision::F32)).unwrap();
            let p = positions(0);
            let f = Frame { t: 0.0, positions: &p, tensions: &[1.0, 2.0, 3.0], desired_m: [0.0; 3], wind_m_s: [0.0; 3], focal_plane_error_m: 0.0, out_of_plane_error_m: 0.0 };
            r.push_frame(&f).unwrap();
        }
        let rec = read_recording(&path).unwrap();
        assert!(rec.complete);
        assert_eq!(rec.frames.len(), 1);
    }

    #[test]
    fn a_cut_off_file_is_refused_or_kept_to_its_whole_frames() {
        let path = tmp("cut.rec");
        write(&path, Precision::F32, 3, false);
        let e = read_recording(&path).unwrap_err();
        assert!(e.contains("truncated after 3 whole frames"), "{e}");
        let mut bytes = std::fs::read(&path).unwrap();
        bytes.truncate(bytes.len() - 7); // part of the third frame
        let rec = Recording::from_bytes(&bytes, true).unwrap();
        assert!(!rec.complete);
        assert_eq!(rec.frames.len(), 2);
        assert!(Recording::from_bytes(&bytes, false).unwrap_err().contains("truncated after 2 whole frames"));
        // Cut inside the header.
        assert!(Recording::from_bytes(&bytes[..30], true).unwrap_err().contains("truncated"));
    }

    #[test]
    fn wrong_magic_version_and_counts_are_errors() {
        let path = tmp("bad.rec");
        write(&path, Precision::F64, 2, true);
        let good = std::fs::read(&path).unwrap();
        let mut b = good.clone();
        b[0] = b'X';
        assert!(Recording::from_bytes(&b, false).unwrap_err().contains("magic"));
        let mut b = good.clone();
        b[8..12].copy_from_slice(&7u32.to_le_bytes());
        assert!(Recording::from_bytes(&b, false).unwrap_err().contains("version 7"));
        let mut b = good.clone();
        let n = b.len();
        b[n - 8..].copy_from_slice(&5u64.to_le_bytes());
        assert!(Recording::from_bytes(&b, false).unwrap_err().contains("counts 5 frames"));
        assert!(Recording::from_bytes(&[], false).unwrap_err().contains("magic"));
    }

    #[test]
    fn bad_paths_and_frames_are_clear_errors() {
        let e = Recorder::create("/nonexistent_dir_for_ta/x.rec", &header(Precision::F32)).unwrap_err();
        assert!(e.contains("cannot create '/nonexistent_dir_for_ta/x.rec'"), "{e}");
        let e = Recorder::create(std::env::temp_dir(), &header(Precision::F32)).unwrap_err();
        assert!(e.contains("cannot create"), "{e}");
        assert!(Recorder::create("", &header(Precision::F32)).unwrap_err().contains("empty"));
        let mut h = header(Precision::F32);
        h.cables[0].elements.push((1, 9));
        assert!(Recorder::create(tmp("h.rec"), &h).unwrap_err().contains("past the 4 nodes"));

        let mut r = Recorder::create(tmp("frames.rec"), &header(Precision::F32)).unwrap();
        let p = positions(0);
        let mut f = Frame { t: 1.0, positions: &p[..3], tensions: &[1.0, 2.0, 3.0], desired_m: [0.0; 3], wind_m_s: [0.0; 3], focal_plane_error_m: 0.0, out_of_plane_error_m: 0.0 };
        assert!(r.push_frame(&f).unwrap_err().contains("3 node positions"));
        f.positions = &p;
        f.tensions = &[1.0];
        assert!(r.push_frame(&f).unwrap_err().contains("1 tensions"));
        f.tensions = &[1.0, 2.0, 3.0];
        r.push_frame(&f).unwrap();
        assert!(r.push_frame(&f).unwrap_err().contains("not a finite time after"));
        f.t = f64::NAN;
        assert!(r.push_frame(&f).unwrap_err().contains("not a finite time after"));
        f.t = 1.0;
        r.finish().unwrap();
        f.t = 2.0;
        assert!(r.push_frame(&f).unwrap_err().contains("finished"));
        assert_eq!(r.frames(), 1);
    }
}

// ---------------------------------------------------------------------------
// From a simulator: what the examples and the FMU record
// ---------------------------------------------------------------------------

use crate::sim::{Outputs, Simulator};

/// Reused buffers of one frame (so a frame allocates nothing of its own).
#[derive(Default)]
pub struct FrameBuffers {
    positions: Vec<[f64; 3]>,
    tensions: Vec<f64>,
}

/// The recording's header from the simulator's layout.
pub fn header_of(sim: &Simulator, title: &str, precision: Precision) -> Header {
    let p = sim.params();
    let model = sim.model();
    let n_tethers = sim.tethers();
    let cables = model
        .cables
        .iter()
        .enumerate()
        .map(|(c, cable)| CableInfo {
            kind: if c < n_tethers { CableKind::Tether(c as u32) } else { CableKind::Leash },
            elements: cable.nodes.windows(2).map(|w| (w[0], w[1])).collect(),
        })
        .collect();
    Header {
        title: title.into(),
        precision,
        nodes: model.n_nodes(),
        cables,
        bodies: vec![
            Body { kind: BodyKind::Payload, node: crate::lar::PAYLOAD, radius_m: 0.5 * p.payload.diameter_m },
            Body { kind: BodyKind::Aerostat, node: sim.aerostat_node(), radius_m: 0.5 * p.aerostat.diameter_m },
        ],
        winches: model.winches.iter().map(|w| w.position.into()).collect(),
        hemisphere_radius_m: p.geometry.hemisphere_radius_m,
    }
}

/// The frame at the simulator's current time, with its outputs `o` (read with the
/// forces, which also refreshes the element tensions the frame takes).
pub fn frame_of<'a>(sim: &Simulator, o: &Outputs, buf: &'a mut FrameBuffers) -> Frame<'a> {
    debug_assert!(o.has_forces, "the frame's tensions are those of outputs with forces");
    let (model, y) = (sim.model(), &sim.state().y);
    buf.positions.clear();
    buf.positions.extend((0..model.n_nodes()).map(|i| <[f64; 3]>::from(model.node_position(y, i))));
    buf.tensions.clear();
    for c in 0..sim.model().cables.len() {
        buf.tensions.extend_from_slice(sim.element_tensions_n(c));
    }
    // Wind at the payload: the mean profile at its height along the wind
    // direction, plus the gust (given over the local mean speed, along, across and up).
    let wind = &sim.state().wind;
    let t = sim.time();
    let speed = if t >= wind.onset_s { wind.speed_m_s } else { 0.0 };
    let u = crate::wind::mean::speed_at(wind, speed, o.payload_m.z);
    let [dx, dy] = crate::wind::mean::direction(wind);
    let [gu, gv, gw] = sim.gust_over_u(crate::lar::PAYLOAD);
    let wind_m_s = [(dx * (1.0 + gu) - dy * gv) * u, (dy * (1.0 + gu) + dx * gv) * u, gw * u];
    Frame {
        t,
        positions: &buf.positions,
        tensions: &buf.tensions,
        desired_m: sim.desired_payload().into(),
        wind_m_s,
        focal_plane_error_m: o.focal_plane_error_m,
        out_of_plane_error_m: o.out_of_plane_error_m,
    }
}
