//! `cargo xtask view ROBOT [--scenario S] [--run DIR]`: one self-contained HTML file (three.js
//! inlined, no network, no server) showing a robot's collision capsules and joints, a scene's
//! obstacles with their surfaces of influence, and recorded runs as animations.
//!
//! Every pose on the page is computed here, by the same forward kinematics as everywhere in
//! modex, and written per frame (run rows are decimated to `fps` frames per simulated second;
//! a shown frame is always one exact pose, never an interpolation).

pub mod three;

use crate::output::CommandError;
use base64::Engine as _;
use glam::{DQuat, DVec3};
use modex_kinematics::scene::{capsule_segment, link_obstacle_distance_from_segment};
use modex_kinematics::{
    Data, JointKind, Model, RobotDescription, Scene, SurfaceMesh, forward_kinematics,
};
use modex_planner::{ActsOn, World};
use modex_sim::mission::{Mission, MissionFile};
use modex_sim::trajectory_file::read_joint_trajectory;
use serde_json::{Value, json};
use std::io::BufRead as _;
use std::path::{Path, PathBuf};

const PAGE: &str = include_str!("../../viewer/page.html");
const VIEWER_JS: &str = include_str!("../../viewer/viewer.js");
/// Points kept per drawn tool path.
const PATH_POINTS: usize = 4000;

/// The options of `cargo xtask view`.
#[derive(clap::Args, Clone, Debug)]
pub struct ViewArgs {
    /// Robot file, embedded fixture name or hyper-N.
    pub robot: String,
    /// Scenario (mission) file: obstacles, surface of influence, start configuration.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// A `cargo xtask run` output folder to animate (its scenario is the default --scenario).
    #[arg(long)]
    pub run: Option<PathBuf>,
    /// A joint trajectory to animate: CSV with `t_s` and a column per joint (`q_0`… or the
    /// joint names), SI units.
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    /// Only these missions of the run (index; repeat the flag for several).
    #[arg(long = "mission")]
    pub missions: Vec<usize>,
    /// Output HTML file (default target/view/<name>.html).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Replace an output file that is not a modex view.
    #[arg(long)]
    pub force: bool,
    /// Frames kept per simulated second of a run (each an exact pose).
    #[arg(long, default_value_t = 60.0)]
    pub fps: f64,
    /// Do not write the PNG still beside the HTML.
    #[arg(long)]
    pub no_screenshot: bool,
}

/// One triangle mesh, as the page draws it.
fn mesh_json(m: &SurfaceMesh) -> Value {
    let vertices: Vec<f32> = m
        .vertices
        .iter()
        .flat_map(|v| [v.x as f32, v.y as f32, v.z as f32])
        .collect();
    let indices: Vec<u32> = m.indices.iter().flatten().copied().collect();
    json!({ "vertices": b64_f32(&vertices), "indices": b64_u32(&indices) })
}

fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}
fn b64_f64(x: &[f64]) -> String {
    b64(&x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>())
}
fn b64_f32(x: &[f32]) -> String {
    b64(&x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>())
}
fn b64_u32(x: &[u32]) -> String {
    b64(&x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>())
}
fn f32s(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// An obstacle as drawn: its surface and the shell of its surface of influence.
#[derive(Clone, Debug)]
struct ViewObstacle {
    name: String,
    acts_on: Option<ActsOn>,
    smooth: bool,
    surface: SurfaceMesh,
    shell: Option<SurfaceMesh>,
}

/// A point cloud (a workspace sample, a scan).
#[derive(Clone, Debug)]
pub struct PointCloud {
    /// Name for the legend.
    pub name: String,
    /// The points (m).
    pub points: Vec<DVec3>,
    /// CSS colour.
    pub colour: String,
    /// Drawn size (m).
    pub size: f64,
}

/// A marker at an event of a run.
#[derive(Clone, Debug)]
struct EventMarker {
    time: f64,
    kind: String,
    label: String,
    position: DVec3,
}

/// One robot's motion: its fixed description and a pose per frame.
#[derive(Clone, Debug)]
pub struct Track {
    label: String,
    group: String,
    info: Value,
    times: Vec<f64>,
    q: Vec<f64>,
    tool: Vec<f64>,
    tool_quat: Vec<f32>,
    capsule_ends: Vec<f32>,
    joint_frames: Vec<f32>,
    clearance: Vec<f32>,
    min_clearance: Vec<f64>,
    planned: Vec<f32>,
    executed: Vec<f32>,
    events: Vec<EventMarker>,
    discovered: Option<Vec<Option<f64>>>,
    end_note: Option<String>,
}

impl Track {
    /// A track of `model` with no frames yet; tracks of one `group` are shown together.
    pub fn new(label: impl Into<String>, group: impl Into<String>, model: &Model) -> Self {
        let capsules: Vec<Value> = model
            .capsules
            .iter()
            .map(|c| {
                json!({
                    "name": c.name,
                    "module": model.joints[c.body.min(model.joints.len().saturating_sub(1))].module,
                    "radius": c.radius,
                })
            })
            .collect();
        let joints: Vec<Value> = model
            .joints
            .iter()
            .map(|j| {
                json!({
                    "name": j.name,
                    "kind": match j.motion.kind() { JointKind::Prismatic => "prismatic", JointKind::Revolute => "revolute" },
                    "role": j.role,
                    "module": j.module,
                    "size": j.cross_section,
                })
            })
            .collect();
        let base = &model.world_from_base;
        let quat = DQuat::from_mat3(&base.rotation);
        Self {
            label: label.into(),
            group: group.into(),
            info: json!({
                "capsules": capsules,
                "joints": joints,
                "base": { "position": base.translation.to_array(), "quaternion": quat.to_array() },
            }),
            times: Vec::new(),
            q: Vec::new(),
            tool: Vec::new(),
            tool_quat: Vec::new(),
            capsule_ends: Vec::new(),
            joint_frames: Vec::new(),
            clearance: Vec::new(),
            min_clearance: Vec::new(),
            planned: Vec::new(),
            executed: Vec::new(),
            events: Vec::new(),
            discovered: None,
            end_note: None,
        }
    }

    /// Appends the pose of `model` at `q` (time `t`), with each capsule's and the tool point's
    /// clearance to `scene` (every obstacle counts: the page shows the physical clearance).
    pub fn push_frame(
        &mut self,
        model: &Model,
        data: &mut Data,
        scene: Option<&Scene>,
        t: f64,
        q: &[f64],
    ) -> Result<(), String> {
        forward_kinematics(model, data, q).map_err(|e| e.to_string())?;
        self.times.push(t);
        self.q.extend_from_slice(q);
        let tool = data.world_from_tool;
        self.tool.extend(tool.translation.to_array());
        let quat = DQuat::from_mat3(&tool.rotation);
        self.tool_quat.extend(quat.to_array().map(|x| x as f32));
        let mut min = f64::INFINITY;
        if let Some(scene) = scene {
            for o in &scene.obstacles {
                min = min.min(o.distance_to_point(tool.translation).0);
            }
        }
        for k in 0..model.capsules.len() {
            let (a, b) = capsule_segment(model, data, k).map_err(|e| e.to_string())?;
            self.capsule_ends.extend(f32s(a));
            self.capsule_ends.extend(f32s(b));
            let mut c = f64::INFINITY;
            if let Some(scene) = scene {
                for o in 0..scene.obstacles.len() {
                    let d = link_obstacle_distance_from_segment(model, scene, k, (a, b), o)
                        .map_err(|e| e.to_string())?;
                    c = c.min(d.distance);
                }
            }
            min = min.min(c);
            self.clearance.push(c as f32);
        }
        for (j, pose) in model.joints.iter().zip(&data.world_from_joint) {
            self.joint_frames.extend(f32s(pose.translation));
            self.joint_frames
                .extend(f32s(pose.rotation * j.motion.axis().unit()));
        }
        self.min_clearance.push(min);
        Ok(())
    }

    /// The number of frames.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.times.len()
    }

    fn to_json(&self) -> Value {
        let mut v = self.info.clone();
        let path = |p: &[f32]| (!p.is_empty()).then(|| b64_f32(p));
        let extra = json!({
            "label": self.label,
            "group": self.group,
            "frames": self.times.len(),
            "times": b64_f64(&self.times),
            "q": b64_f64(&self.q),
            "tool": b64_f64(&self.tool),
            "tool_quat": b64_f32(&self.tool_quat),
            "capsule_ends": b64_f32(&self.capsule_ends),
            "joint_frames": b64_f32(&self.joint_frames),
            "clearance": b64_f32(&self.clearance),
            "min_clearance": b64_f64(&self.min_clearance),
            "planned": path(&self.planned),
            "executed": path(&self.executed),
            "events": self.events.iter().map(|e| json!({
                "time": e.time, "kind": e.kind, "label": e.label, "position": e.position.to_array(),
            })).collect::<Vec<_>>(),
            "discovered": self.discovered,
            "end_note": self.end_note,
        });
        if let (Some(v), Value::Object(extra)) = (v.as_object_mut(), extra) {
            v.extend(extra);
        }
        v
    }
}

/// Everything one HTML file shows.
#[derive(Clone, Debug)]
pub struct View {
    title: String,
    notes: Vec<String>,
    influence: Option<f64>,
    obstacles: Vec<ViewObstacle>,
    clouds: Vec<PointCloud>,
    tracks: Vec<Track>,
}

impl View {
    /// An empty view.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            notes: Vec::new(),
            influence: None,
            obstacles: Vec::new(),
            clouds: Vec::new(),
            tracks: Vec::new(),
        }
    }

    /// A line of text beside the legend.
    pub fn note(&mut self, text: impl Into<String>) {
        self.notes.push(text.into());
    }

    /// The obstacles of `world`, each with its shell at the surface of influence `influence`.
    pub fn add_world(&mut self, world: &World, influence: f64) -> Result<(), String> {
        self.influence = Some(influence);
        for (o, acts_on) in world.scene.obstacles.iter().zip(&world.acts_on) {
            let shell = if influence > 0.0 {
                Some(
                    o.offset_surface_mesh(influence)
                        .map_err(|e| e.to_string())?,
                )
            } else {
                None
            };
            self.obstacles.push(ViewObstacle {
                name: o.name.clone(),
                acts_on: Some(*acts_on),
                smooth: matches!(
                    o.shape,
                    modex_kinematics::ObstacleShape::Ball { .. }
                        | modex_kinematics::ObstacleShape::Capsule { .. }
                ),
                surface: o.surface_mesh(),
                shell,
            });
        }
        Ok(())
    }

    /// Adds a point cloud.
    pub fn add_cloud(&mut self, cloud: PointCloud) {
        self.clouds.push(cloud);
    }

    /// Adds a track (it must have at least one frame).
    pub fn add_track(&mut self, track: Track) -> Result<(), String> {
        if track.times.is_empty() {
            return Err(format!("track `{}` has no frame to show", track.label));
        }
        self.tracks.push(track);
        Ok(())
    }

    fn to_json(&self) -> Value {
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, t) in self.tracks.iter().enumerate() {
            match groups.iter_mut().find(|(g, _)| *g == t.group) {
                Some((_, members)) => members.push(i),
                None => groups.push((t.group.clone(), vec![i])),
            }
        }
        json!({
            "generator": "modex view",
            "title": self.title,
            "notes": self.notes,
            "three": three::THREE_VERSION,
            "influence": self.influence,
            "obstacles": self.obstacles.iter().map(|o| json!({
                "name": o.name,
                "acts_on": o.acts_on.map(|a| match a {
                    ActsOn::EePoint => "ee_point",
                    ActsOn::LinkCapsules => "link_capsules",
                    ActsOn::Both => "both",
                }),
                "smooth": o.smooth,
                "surface": mesh_json(&o.surface),
                "shell": o.shell.as_ref().map(mesh_json),
            })).collect::<Vec<_>>(),
            "clouds": self.clouds.iter().map(|c| json!({
                "name": c.name,
                "points": b64_f32(&c.points.iter().flat_map(|p| f32s(*p)).collect::<Vec<_>>()),
                "color": c.colour,
                "size": c.size,
            })).collect::<Vec<_>>(),
            "groups": groups.iter().map(|(name, tracks)| json!({"name": name, "tracks": tracks})).collect::<Vec<_>>(),
            "tracks": self.tracks.iter().map(Track::to_json).collect::<Vec<_>>(),
        })
    }

    /// The page: the template with three.js, the data and the viewer script inlined.
    pub fn html(&self, three: &three::ThreeJs) -> Result<String, String> {
        if self.tracks.is_empty() {
            return Err("a view needs at least one robot track".into());
        }
        // `<` never occurs in JSON outside strings, so escaping it everywhere keeps the data
        // from closing its <script> element and leaves the JSON equal.
        let data = serde_json::to_string(&self.to_json())
            .map_err(|e| e.to_string())?
            .replace('<', "\\u003c");
        let title = self
            .title
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let mut out = String::with_capacity(
            PAGE.len()
                + three.module.len()
                + three.orbit_controls.len()
                + data.len()
                + VIEWER_JS.len(),
        );
        let mut rest = PAGE;
        while let Some(start) = rest.find("{{") {
            let end = rest[start..]
                .find("}}")
                .map(|e| start + e)
                .ok_or("unclosed placeholder in page.html")?;
            out.push_str(&rest[..start]);
            out.push_str(match &rest[start + 2..end] {
                "TITLE" => &title,
                "THREE" => &three.module,
                "ORBIT" => &three.orbit_controls,
                "DATA" => &data,
                "VIEWER" => VIEWER_JS,
                other => return Err(format!("unknown placeholder {other} in page.html")),
            });
            rest = &rest[end + 2..];
        }
        out.push_str(rest);
        Ok(out)
    }
}

/// Whether `path` holds a file this command wrote (safe to replace without `--force`).
fn is_view(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| {
        let head = &b[..b.len().min(4096)];
        String::from_utf8_lossy(head).contains("<meta name=\"generator\" content=\"modex view\">")
    })
}

/// Writes `view` to `path` (refusing to replace a file that is not a view unless `force`) and,
/// when asked and Chromium is there, a PNG still beside it (`<path>.png`, the last frame).
pub fn write(view: &View, path: &Path, force: bool, screenshot: bool) -> Result<(), CommandError> {
    if path.exists() && !force && !is_view(path) {
        return Err(CommandError::Input(format!(
            "{} exists and is not a modex view; pass --force to replace it or -o to write elsewhere",
            path.display()
        )));
    }
    let three = three::load()?;
    let html = view.html(&three)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    crate::output::write_atomic(path, html.as_bytes())?;
    if screenshot {
        match crate::chromium::find() {
            Some(chromium) => {
                let png = path.with_extension("png");
                crate::chromium::screenshot(&chromium, path, "t=end", (1280, 800), &png)?;
            }
            None => eprintln!(
                "note: no Chromium, so no PNG still of {} (install Debian's chromium or set MODEX_CHROMIUM)",
                path.display()
            ),
        }
    }
    Ok(())
}

/// `description`'s robot with its base moved by `offset` (m): for robots shown side by side.
pub fn placed(description: &RobotDescription, offset: DVec3) -> Result<Model, String> {
    let mut d = description.clone();
    for (b, o) in d.base_translation.iter_mut().zip(offset.to_array()) {
        *b += o;
    }
    Model::from_description(&d).map_err(|e| format!("{}: {e}", d.name))
}

/// A one-frame track of `model` at `q` (no scene: no clearances).
pub fn still_track(label: &str, group: &str, model: &Model, q: &[f64]) -> Result<Track, String> {
    let mut track = Track::new(label, group, model);
    let mut data = model.create_data();
    track.push_frame(model, &mut data, None, 0.0, q)?;
    Ok(track)
}

// ---- `cargo xtask view` on a robot, a scenario and a run --------------------------------------

fn input(e: impl std::fmt::Display) -> CommandError {
    CommandError::Input(e.to_string())
}

/// A run's `summary.json`, as far as the viewer reads it.
struct RunSummary {
    scenario: Option<String>,
    config_hash: String,
    quick: bool,
    runs: Vec<RunEntry>,
}

struct RunEntry {
    folder: String,
    ticks: u64,
    events: Vec<Value>,
}

fn read_summary(dir: &Path) -> Result<RunSummary, CommandError> {
    let path = dir.join("summary.json");
    let file = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        input(format!(
            "{file}: cannot read: {e} (is {} the output folder of `cargo xtask run`?)",
            dir.display()
        ))
    })?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| input(format!("{file}: not valid JSON: {e}")))?;
    let field = |v: &Value, name: &str| -> Result<String, CommandError> {
        v.get(name)
            .and_then(Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| input(format!("{file}: field `{name}` is missing or not a string")))
    };
    let runs = v
        .get("runs")
        .and_then(Value::as_array)
        .ok_or_else(|| input(format!("{file}: field `runs` is missing or not a list")))?;
    let runs = runs
        .iter()
        .enumerate()
        .map(|(i, r)| {
            Ok(RunEntry {
                folder: field(r, "folder")
                    .map_err(|_| input(format!("{file}: runs[{i}].folder is missing")))?,
                ticks: r.get("ticks").and_then(Value::as_u64).ok_or_else(|| {
                    input(format!("{file}: runs[{i}].ticks is missing or not a count"))
                })?,
                events: r
                    .get("events")
                    .and_then(Value::as_array)
                    .cloned()
                    .unwrap_or_default(),
            })
        })
        .collect::<Result<Vec<_>, CommandError>>()?;
    Ok(RunSummary {
        scenario: v
            .get("scenario")
            .and_then(Value::as_str)
            .map(str::to_string),
        config_hash: field(&v, "config_hash")?,
        quick: v.get("budget").and_then(Value::as_str) == Some("quick"),
        runs,
    })
}

/// A short label of a mission event (the `event` tag of `modex_sim::mission::EventKind`).
fn event_label(e: &Value) -> (String, String) {
    let kind = e
        .get("event")
        .and_then(Value::as_str)
        .unwrap_or("event")
        .to_string();
    let s = |k: &str| {
        e.get(k).map_or(String::new(), |v| {
            v.as_str().map_or_else(|| v.to_string(), str::to_string)
        })
    };
    let label = match kind.as_str() {
        "obstacle_discovered" => format!("discovered {}", s("name")),
        "replanned" => format!("re-plan ({})", s("status").to_lowercase()),
        "planner_stuck" => format!("planner stuck ({})", s("status").to_lowercase()),
        "waypoint_reached" => format!(
            "waypoint {} reached",
            e.get("waypoint")
                .and_then(Value::as_u64)
                .map_or(0, |w| w + 1)
        ),
        "goal_sphere_entered" => "goal sphere entered".into(),
        "goal_sphere_left" => "goal sphere left".into(),
        "goal_reached" => "goal reached".into(),
        "collision" => format!("collision {} / {}", s("link"), s("obstacle")),
        "joint_limit" => format!("limit {}", s("name")),
        "diverged" => "diverged".into(),
        other => other.replace('_', " "),
    };
    (kind, label)
}

/// The columns of `steps.csv` the viewer reads.
struct Columns {
    t: usize,
    reference: [usize; 3],
    tool: [usize; 3],
    q: Vec<usize>,
    count: usize,
}

fn columns(header: &str, file: &str, n: usize, controlled: bool) -> Result<Columns, CommandError> {
    let names: Vec<&str> = header.trim_end().split(',').collect();
    let find = |name: &str| {
        names.iter().position(|c| *c == name).ok_or_else(|| {
            input(format!("{file}: the header has no column `{name}` (is it a steps.csv of `cargo xtask run`?)"))
        })
    };
    let q = (0..n)
        .map(|j| {
            find(&if controlled {
                format!("q_{j}")
            } else {
                format!("q_ref_{j}")
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Columns {
        t: find("t_s")?,
        reference: [find("ref_x_m")?, find("ref_y_m")?, find("ref_z_m")?],
        tool: [find("tool_x_m")?, find("tool_y_m")?, find("tool_z_m")?],
        q,
        count: names.len(),
    })
}

/// Turns a run's rows (time, q, planned and executed tool position), in time order, into a
/// track: a frame at `fps` per simulated second (and at the last row), the tool paths
/// (at most [`PATH_POINTS`] points each), and a marker per event where the run then was.
pub struct TrackRecorder<'a> {
    track: Track,
    model: &'a Model,
    data: Data,
    scene: &'a Scene,
    period: f64,
    next_frame: f64,
    stride: usize,
    rows: usize,
    events: Vec<(f64, String, String)>,
    next_event: usize,
    last: Option<(f64, Vec<f64>)>,
    last_tool: DVec3,
    last_shown: bool,
}

impl<'a> TrackRecorder<'a> {
    /// A recorder for `track` of `model` in `world`; `events` are the run's mission events as
    /// JSON (the serialised `modex_sim::mission::MissionEvent`), `expected_rows` sizes the
    /// path decimation.
    pub fn new(
        mut track: Track,
        model: &'a Model,
        world: &'a World,
        events: &[Value],
        fps: f64,
        expected_rows: usize,
    ) -> Self {
        let mut list: Vec<(f64, String, String)> = events
            .iter()
            .map(|e| {
                let (kind, label) = event_label(e);
                (
                    e.get("time").and_then(Value::as_f64).unwrap_or(f64::NAN),
                    kind,
                    label,
                )
            })
            .filter(|(t, _, _)| t.is_finite())
            .collect();
        list.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut discovered = vec![None; world.scene.obstacles.len()];
        for e in events {
            if e.get("event").and_then(Value::as_str) != Some("obstacle_discovered") {
                continue;
            }
            if let (Some(i), Some(t)) = (
                e.get("obstacle").and_then(Value::as_u64),
                e.get("time").and_then(Value::as_f64),
            ) && let Some(slot) = discovered.get_mut(i as usize)
            {
                slot.get_or_insert(t);
            }
        }
        track.discovered = Some(discovered);
        Self {
            track,
            model,
            data: model.create_data(),
            scene: &world.scene,
            period: 1.0 / fps,
            next_frame: f64::NEG_INFINITY,
            stride: (expected_rows / PATH_POINTS).max(1),
            rows: 0,
            events: list,
            next_event: 0,
            last: None,
            last_tool: DVec3::ZERO,
            last_shown: true,
        }
    }

    /// One row (`planned` is `None` for a bare joint trajectory). Times must increase; a
    /// non-finite q ends the track (the run stopped there).
    pub fn row(
        &mut self,
        t: f64,
        q: &[f64],
        planned: Option<DVec3>,
        executed: DVec3,
    ) -> Result<(), String> {
        if let Some((t_prev, _)) = &self.last {
            if !(t > *t_prev) {
                return Err(format!("time {t} s does not follow {t_prev} s"));
            }
        } else if !t.is_finite() {
            return Err(format!("time `{t}` is not finite"));
        }
        if self.track.end_note.is_some() {
            return Ok(());
        }
        if q.iter().any(|x| !x.is_finite()) {
            self.track.end_note = Some(format!(
                "the joint positions are not finite from t = {t} s on (the run stopped there)"
            ));
            return Ok(());
        }
        if self.rows.is_multiple_of(self.stride) {
            if let Some(p) = planned {
                self.track.planned.extend(f32s(p));
            }
            self.track.executed.extend(f32s(executed));
        }
        while self.next_event < self.events.len() && self.events[self.next_event].0 <= t + 1e-12 {
            let (time, kind, label) = self.events[self.next_event].clone();
            self.track.events.push(EventMarker {
                time,
                kind,
                label,
                position: executed,
            });
            self.next_event += 1;
        }
        self.last_shown = false;
        if t + 1e-9 >= self.next_frame {
            self.track
                .push_frame(self.model, &mut self.data, Some(self.scene), t, q)?;
            self.next_frame = if self.next_frame.is_finite() {
                self.next_frame + self.period
            } else {
                t + self.period
            };
            self.last_shown = true;
        }
        self.last = Some((t, q.to_vec()));
        self.last_tool = executed;
        self.rows += 1;
        Ok(())
    }

    /// The track: the last row is always a frame; events after it (the guard stops a plant
    /// between ticks) are marked where the record ends.
    pub fn finish(mut self) -> Result<Track, String> {
        let Some((t_end, q_end)) = self.last.take() else {
            return Err("no rows".into());
        };
        for (time, kind, label) in self.events.drain(self.next_event..) {
            self.track.events.push(EventMarker {
                time,
                kind,
                label,
                position: self.last_tool,
            });
        }
        if !self.last_shown {
            self.track
                .push_frame(self.model, &mut self.data, Some(self.scene), t_end, &q_end)?;
        }
        Ok(self.track)
    }
}

/// A track from a mission's recorded ticks (`StepRecorder`): the plant's q when controlled,
/// else the reference q, drawn on `model` (the mission's `executed_model`).
pub fn track_from_steps(
    label: &str,
    group: &str,
    model: &Model,
    world: &World,
    steps: &[modex_sim::mission::RecordedStep],
    events: &[modex_sim::mission::MissionEvent],
    fps: f64,
) -> Result<Track, String> {
    let events: Vec<Value> = events
        .iter()
        .map(|e| serde_json::to_value(e).map_err(|e| e.to_string()))
        .collect::<Result<_, _>>()?;
    let mut rec = TrackRecorder::new(
        Track::new(label, group, model),
        model,
        world,
        &events,
        fps,
        steps.len(),
    );
    for s in steps {
        let q = s.q.as_ref().unwrap_or(&s.q_reference);
        rec.row(
            s.time,
            q,
            Some(DVec3::from_array(s.reference_position)),
            DVec3::from_array(s.tool),
        )?;
    }
    rec.finish()
}

/// Reads one mission's `steps.csv` of a `cargo xtask run` folder into a track.
fn read_track(
    path: &Path,
    mission: &Mission,
    world: &World,
    entry: &RunEntry,
    label: &str,
    fps: f64,
) -> Result<Track, CommandError> {
    let file = path.display().to_string();
    let model = mission
        .executed_model()
        .map_err(|e| input(format!("{file}: {e}")))?;
    let n = model.nq();
    let f = std::fs::File::open(path).map_err(|e| input(format!("{file}: cannot read: {e}")))?;
    let mut lines = std::io::BufReader::new(f).lines();
    let header = lines
        .next()
        .ok_or_else(|| input(format!("{file}: empty file")))?
        .map_err(|e| input(format!("{file}: cannot read: {e}")))?;
    let cols = columns(&header, &file, n, mission.control.is_some())?;
    let mut rec = TrackRecorder::new(
        Track::new(label, label, &model),
        &model,
        world,
        &entry.events,
        fps,
        entry.ticks as usize,
    );
    let mut q = vec![0.0; n];
    for (i, line) in lines.enumerate() {
        let number = i + 2;
        let line = line.map_err(|e| input(format!("{file}: line {number}: cannot read: {e}")))?;
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != cols.count {
            return Err(input(format!(
                "{file}: line {number} has {} fields, the header {} (a truncated or corrupt run file)",
                fields.len(),
                cols.count
            )));
        }
        let value = |c: usize| -> Result<f64, CommandError> {
            fields[c].trim().parse::<f64>().map_err(|_| {
                input(format!(
                    "{file}: line {number}: column {}: `{}` is not a number",
                    c + 1,
                    fields[c]
                ))
            })
        };
        let p = |c: [usize; 3]| -> Result<DVec3, CommandError> {
            Ok(DVec3::new(value(c[0])?, value(c[1])?, value(c[2])?))
        };
        let t = value(cols.t)?;
        for (j, c) in cols.q.iter().enumerate() {
            q[j] = value(*c)?;
        }
        rec.row(t, &q, Some(p(cols.reference)?), p(cols.tool)?)
            .map_err(|e| input(format!("{file}: line {number}: {e}")))?;
    }
    rec.finish()
        .map_err(|e| input(format!("{file}: {e} after the header")))
}

/// Reads a joint trajectory file (`modex_sim::trajectory_file`: a `t_s` column and one per
/// joint, `q_j` or the joint's name, SI units) into a track of `model`. The executed tool path
/// is the FK of each row.
fn read_trajectory(
    path: &Path,
    model: &Model,
    world: Option<&World>,
    fps: f64,
) -> Result<Track, CommandError> {
    let file = path.display().to_string();
    let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    let trajectory = read_joint_trajectory(path, &names).map_err(input)?;
    let empty = World::acting_on_both(Scene::default());
    let world = world.unwrap_or(&empty);
    let label = stem(path);
    let mut rec = TrackRecorder::new(
        Track::new(&label, &label, model),
        model,
        world,
        &[],
        fps,
        trajectory.len(),
    );
    let mut data = model.create_data();
    for ((t, q), number) in trajectory
        .time
        .iter()
        .zip(&trajectory.q)
        .zip(&trajectory.lines)
    {
        let tool = if q.iter().all(|x| x.is_finite()) {
            forward_kinematics(model, &mut data, q)
                .map_err(|e| input(format!("{file}: line {number}: {e}")))?;
            data.world_from_tool.translation
        } else {
            DVec3::ZERO
        };
        rec.row(*t, q, None, tool)
            .map_err(|e| input(format!("{file}: line {number}: {e}")))?;
    }
    rec.finish()
        .map_err(|e| input(format!("{file}: {e} after the header")))
}

/// Resolves a path written in a run summary: as given, else from the workspace root.
fn summary_path(p: &str) -> PathBuf {
    let path = PathBuf::from(p);
    if path.exists() || path.is_absolute() {
        path
    } else {
        crate::output::workspace_root().join(path)
    }
}

fn load_scenario(path: &Path) -> Result<(MissionFile, String), CommandError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input(format!("{}: cannot read: {e}", path.display())))?;
    let file = modex_sim::load_mission_file(path).map_err(input)?;
    Ok((file, text))
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .or_else(|| p.file_name())
        .map_or_else(|| "view".into(), |s| s.to_string_lossy().into_owned())
}

/// `cargo xtask view`: builds the view and writes it; returns the HTML file's path.
pub fn run(args: &ViewArgs) -> Result<PathBuf, CommandError> {
    if args.run.is_some() && args.trajectory.is_some() {
        return Err(input("pass --run or --trajectory, not both"));
    }
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 10_000.0) {
        return Err(input(format!(
            "--fps must be a number of frames per simulated second in (0, 10000], got {}",
            args.fps
        )));
    }
    let description = crate::robots::resolve(&args.robot).map_err(input)?;
    let robot_model =
        Model::from_description(&description).map_err(|e| input(format!("{}: {e}", args.robot)))?;
    let summary = args.run.as_deref().map(read_summary).transpose()?;
    let scenario_path = match (&args.scenario, &summary) {
        (Some(s), _) => Some(s.clone()),
        (None, Some(s)) => s.scenario.as_deref().map(summary_path),
        (None, None) => None,
    };
    let scenario = scenario_path.as_deref().map(load_scenario).transpose()?;
    let name = match (&args.run, &scenario_path) {
        (Some(r), _) => stem(r),
        (None, _) if args.trajectory.is_some() => stem(
            args.trajectory
                .as_deref()
                .unwrap_or(Path::new("trajectory")),
        ),
        (None, Some(s)) => stem(s),
        (None, None) => stem(Path::new(&args.robot)),
    };
    let mut view = View::new(match &scenario {
        Some((f, _)) => format!("{} — {}", f.scenario.name, description.name),
        None => description.name.clone(),
    });
    if let Some((file, _)) = &scenario {
        view.add_world(&file.scenario.world, file.scenario.surface_of_influence)
            .map_err(input)?;
    }
    match (&summary, &scenario) {
        (Some(summary), Some((file, text))) => {
            let run_dir = args.run.as_deref().unwrap_or(Path::new("."));
            if file.scenario.robot_description != description {
                return Err(input(format!(
                    "the run in {} is of the scenario's robot `{}`, not of `{}`",
                    run_dir.display(),
                    file.scenario.robot,
                    args.robot
                )));
            }
            let hash = crate::run::config_hash(file, text, summary.quick);
            if hash != summary.config_hash {
                return Err(input(format!(
                    "{} was run from another configuration (config hash {}, the scenario's is now {hash}); run `cargo xtask run` on the scenario again",
                    run_dir.display(),
                    summary.config_hash
                )));
            }
            if let Some(k) = args.missions.iter().find(|k| **k >= summary.runs.len()) {
                return Err(input(format!(
                    "--mission {k}: the run has missions 0..{}",
                    summary.runs.len().saturating_sub(1)
                )));
            }
            if summary.runs.len() != file.missions.len() {
                return Err(input(format!(
                    "{}: {} runs in summary.json, the scenario has {} missions",
                    run_dir.display(),
                    summary.runs.len(),
                    file.missions.len()
                )));
            }
            for (k, (entry, mission)) in summary.runs.iter().zip(&file.missions).enumerate() {
                if !args.missions.is_empty() && !args.missions.contains(&k) {
                    continue;
                }
                let label = match &mission.control {
                    Some(c) => format!("{k}: {} on {}", c.label, c.plant.label),
                    None => format!("{k}: kinematic"),
                };
                let track = read_track(
                    &run_dir.join(&entry.folder).join("steps.csv"),
                    mission,
                    &file.scenario.world,
                    entry,
                    &label,
                    args.fps,
                )?;
                view.add_track(track).map_err(input)?;
            }
            view.note(format!(
                "{} mission(s) of {}: poses every {:.1} ms of simulated time",
                view.tracks.len(),
                run_dir.display(),
                1000.0 / args.fps
            ));
        }
        (Some(_), None) => {
            return Err(input(
                "the run's summary.json names no scenario file; pass --scenario",
            ));
        }
        (None, scenario) if args.trajectory.is_some() => {
            let path = args.trajectory.as_deref().unwrap_or(Path::new(""));
            let world = scenario.as_ref().map(|(f, _)| &f.scenario.world);
            view.add_track(read_trajectory(path, &robot_model, world, args.fps)?)
                .map_err(input)?;
        }
        (None, scenario) => {
            let n = robot_model.nq();
            let q = scenario
                .as_ref()
                .and_then(|(f, _)| f.scenario.start.q.clone())
                .filter(|q| q.len() == n)
                .unwrap_or_else(|| vec![0.0; n]);
            let mut track = Track::new(
                description.name.clone(),
                description.name.clone(),
                &robot_model,
            );
            let mut data = robot_model.create_data();
            let scene = scenario.as_ref().map(|(f, _)| &f.scenario.world.scene);
            track
                .push_frame(&robot_model, &mut data, scene, 0.0, &q)
                .map_err(input)?;
            view.add_track(track).map_err(input)?;
        }
    }
    let out = args.output.clone().unwrap_or_else(|| {
        crate::output::workspace_root()
            .join("target/view")
            .join(format!("{name}.html"))
    });
    write(&view, &out, args.force, !args.no_screenshot)?;
    Ok(out)
}
