//! Experiment `workspace` (SPEC E6, E7, §2.15): the single-module workspace and its shape
//! progression (Fig. 18, against a classic 1-DOF link), one 3-DOF module against one JPL 2-DOF
//! link (Fig. 19), and the proposed 7-DOF arm against the JPL-type serpentine arm: volumes with
//! the convergence rule, the three projections (Fig. 20) and the axisymmetry IoU.

use crate::figures::{GridPanel, grid_panels};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Error, ExperimentView, Outcome, verdict};
use glam::DVec3;
use modex_kinematics::analysis::workspace::{
    Occupancy, Plane, VolumeEstimate, projection, rotated_iou, sample_tool_positions,
    volume_with_convergence,
};
use modex_kinematics::module::defaults;
use modex_kinematics::{Model, RobotDescription, tool_pose};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

/// Seed of every sample of this experiment.
pub const SEED: u64 = 0;
/// Samples of the 7-DOF arms (E7).
pub const ARM_SAMPLES: usize = 1_000_000;
/// Samples of the single-module volume (E6, SPEC check 47).
pub const MODULE_SAMPLES: usize = 400_000;
/// Points drawn per figure cloud (a uniform prefix of the seeded samples).
pub const FIGURE_POINTS: usize = 20_000;
/// Voxel edge of the arm volumes (m).
pub const ARM_VOXEL: f64 = 0.005;
/// Voxel edge of the module volumes (m).
pub const MODULE_VOXEL: f64 = 0.001;
/// Pixel edge of the projected areas (m), SPEC E7.
pub const AREA_PIXEL: f64 = 0.001;
/// Pixel edge of the figures (m): 2 mm, where SPEC E7 draws 1 mm, because a 1 mm image of
/// 10⁶ samples is mostly sampling holes and its SVG runs to tens of MB.
pub const FIGURE_PIXEL: f64 = 0.002;
/// Pixel edge of the IoU metric (m).
pub const IOU_PIXEL: f64 = 0.005;
/// Rotation angles of the axisymmetry metric (deg).
pub const IOU_ANGLES_DEG: [f64; 3] = [15.0, 30.0, 45.0];

fn single_module(r: f64) -> Result<Model, Error> {
    Model::from_description(&module_description(r)).map_err(Error::from)
}

/// One default module whose pitch link is `r` long (m).
fn module_description(r: f64) -> RobotDescription {
    RobotDescription {
        name: format!("module-r{}mm", (r * 1000.0).round()),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules: vec![defaults::extendable3([0.09, 0.09, r], [0.35, 0.30, 0.10])],
    }
}

fn single_jpl_link() -> Result<Model, Error> {
    Model::from_description(&RobotDescription {
        name: "jpl-link".into(),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules: vec![defaults::serpentine2(0.3)],
    })
    .map_err(Error::from)
}

/// Tool positions with only the joints in `free` sampled (seeded, stream `stream`); the others
/// at 0 (their lower limit when 0 is outside the range).
fn sample_subset(
    model: &Model,
    free: &[bool],
    samples: usize,
    stream: u64,
) -> Result<Vec<DVec3>, Error> {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    rng.set_stream(stream);
    let fixed: Vec<f64> = model
        .joints
        .iter()
        .map(|j| {
            if j.limits.is_continuous() {
                0.5
            } else {
                ((0.0 - j.limits.lower) / (j.limits.upper - j.limits.lower)).clamp(0.0, 1.0)
            }
        })
        .collect();
    (0..samples)
        .map(|_| {
            let u: Vec<f64> = free
                .iter()
                .zip(&fixed)
                .map(|(&f, &u0)| if f { rng.random::<f64>() } else { u0 })
                .collect();
            let q = model.configuration_from_unit(&u);
            Ok(tool_pose(model, &q)?.translation)
        })
        .collect()
}

/// A point cloud drawn as its occupancy image at [`FIGURE_PIXEL`].
fn cloud(title: &str, points: &[DVec3], plane: Plane) -> Result<GridPanel, String> {
    let occ = projection(points, plane, FIGURE_PIXEL).map_err(|e| e.to_string())?;
    Ok(grid(title, &occ))
}

fn grid(title: &str, occ: &Occupancy) -> GridPanel {
    let axis = ["x (mm)", "y (mm)", "z (mm)"];
    let [a, b] = occ.plane.axes();
    GridPanel {
        title: title.into(),
        x_label: axis[a].into(),
        y_label: axis[b].into(),
        origin: (
            1000.0 * occ.origin[0] as f64 * occ.pixel,
            1000.0 * occ.origin[1] as f64 * occ.pixel,
        ),
        cell: (1000.0 * occ.pixel, 1000.0 * occ.pixel),
        equal_axes: true,
        width: occ.width,
        cells: occ.cells.iter().map(|&c| c.then_some(0)).collect(),
        legend: vec!["reachable".into()],
    }
}

/// E6 and E7's result: the module's shape checks and volumes, and the two arms' volumes,
/// projections and symmetry metrics.
#[derive(Clone, Debug, Serialize)]
pub struct WorkspaceStudy {
    /// The seed of every sample.
    pub seed: u64,
    /// E6: one module.
    pub module: ModuleWorkspace,
    /// E7: the proposed 7-DOF arm.
    pub proposed: ArmWorkspace,
    /// E7: the JPL-type serpentine arm.
    pub jpl: ArmWorkspace,
    /// Sample counts and pixel sizes.
    pub settings: WorkspaceSettings,
    /// E6 and E7's claims.
    pub claims: Vec<Claim>,
    /// The point clouds Figs. 18–19 draw (not in the summary).
    #[serde(skip)]
    pub clouds: ModuleClouds,
    /// The 3-D views: the two arms with their workspace clouds, the module's arc, shell and
    /// solid (not in the summary).
    #[serde(skip)]
    pub views: Vec<ExperimentView>,
}

/// E6: one module's shape and volume against the closed form.
#[derive(Clone, Debug, Serialize)]
pub struct ModuleWorkspace {
    /// r = 40 mm.
    pub r40: ModuleVolume,
    /// r = 180 mm.
    pub r180: ModuleVolume,
    /// max distance of the arc and shell samples from the r = 180 mm sphere (m).
    pub sphere_residual_m: f64,
    /// max distance of the pitch-only arc from the x–z plane (m).
    pub arc_off_plane_m: f64,
    /// The cap's largest polar angle (deg).
    pub cap_half_angle_deg: f64,
    /// x–y IoU of the module's workspace under a 45° rotation.
    pub iou45_module: f64,
    /// The same for one JPL 2-DOF link.
    pub iou45_jpl_link: f64,
}

/// A module's sampled volume and the closed form 0.5πr²·stroke.
#[derive(Clone, Debug, Serialize)]
pub struct ModuleVolume {
    /// The sampled estimate.
    pub volume: VolumeSummary,
    /// The closed form (cm³).
    pub analytic_cm3: f64,
}

/// A volume estimate with its convergence rule, in cm³.
#[derive(Clone, Debug, Serialize)]
pub struct VolumeSummary {
    /// Samples N.
    pub samples: usize,
    /// Voxel edge (m).
    pub voxel_m: f64,
    /// Volume at N samples.
    pub volume_cm3: f64,
    /// Volume at 2N.
    pub volume_2n_cm3: f64,
    /// Volume at half the voxel edge.
    pub volume_half_voxel_cm3: f64,
    /// Relative change N → 2N.
    pub relative_change_samples: f64,
    /// Relative change h → h/2.
    pub relative_change_voxel: f64,
    /// Whether both changes are within the rule's tolerance.
    pub converged: bool,
}

impl From<&VolumeEstimate> for VolumeSummary {
    fn from(v: &VolumeEstimate) -> Self {
        Self {
            samples: v.samples,
            voxel_m: v.voxel,
            volume_cm3: v.volume * 1e6,
            volume_2n_cm3: v.volume_double_samples * 1e6,
            volume_half_voxel_cm3: v.volume_half_voxel * 1e6,
            relative_change_samples: v.relative_change_samples,
            relative_change_voxel: v.relative_change_voxel,
            converged: v.converged,
        }
    }
}

/// One 7-DOF arm's workspace.
#[derive(Clone, Debug, Serialize)]
pub struct ArmWorkspace {
    /// The arm.
    #[serde(skip)]
    pub name: String,
    /// Its volume.
    pub volume: VolumeSummary,
    /// The rotation angles of the IoU (deg).
    pub iou_angles_deg: [f64; 3],
    /// x–y IoU under each rotation.
    pub iou: Vec<f64>,
    /// Projected areas (cm²).
    pub projected_area_cm2: ProjectedAreas,
    /// y–z IoU under the mirror y → −y.
    pub mirror_iou_yz: f64,
    /// The x–y, x–z, y–z projections Fig. 20 draws (not in the summary).
    #[serde(skip)]
    pub projections: Vec<Occupancy>,
}

/// Areas of the three projections (cm²).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ProjectedAreas {
    /// x–y.
    pub xy: f64,
    /// x–z.
    pub xz: f64,
    /// y–z.
    pub yz: f64,
}

/// Sample counts and pixel sizes of E7.
#[derive(Clone, Debug, Serialize)]
pub struct WorkspaceSettings {
    /// Samples per arm.
    pub arm_samples: usize,
    /// Voxel edge of the arm volumes (m).
    pub arm_voxel_m: f64,
    /// Pixel edge of the figures (m).
    pub figure_pixel_m: f64,
    /// Pixel edge of the areas (m).
    pub area_pixel_m: f64,
    /// Pixel edge of the IoU (m).
    pub iou_pixel_m: f64,
}

/// The tool positions Figs. 18–19 draw.
#[derive(Clone, Debug, Default)]
pub struct ModuleClouds {
    /// A classic 1-DOF link.
    pub one_dof: Vec<DVec3>,
    /// The module with pitch only.
    pub pitch_only: Vec<DVec3>,
    /// Pitch and roll.
    pub shell: Vec<DVec3>,
    /// All three joints.
    pub solid: Vec<DVec3>,
    /// One JPL 2-DOF link.
    pub jpl_link: Vec<DVec3>,
}

fn arm(name: &str, model: &Model, samples: usize) -> Result<ArmWorkspace, Error> {
    let volume = volume_with_convergence(model, samples, ARM_VOXEL, SEED)?;
    let points = sample_tool_positions(model, samples, SEED)?;
    let iou = IOU_ANGLES_DEG
        .iter()
        .map(|d| rotated_iou(&points, IOU_PIXEL, d.to_radians()))
        .collect::<Result<Vec<_>, _>>()?;
    let planes = [Plane::Xy, Plane::Xz, Plane::Yz];
    let mut areas = [0.0; 3];
    for (area, &p) in areas.iter_mut().zip(&planes) {
        *area = projection(&points, p, AREA_PIXEL)?.area();
    }
    let projections = planes
        .iter()
        .map(|&p| projection(&points, p, FIGURE_PIXEL))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ArmWorkspace {
        name: name.into(),
        volume: VolumeSummary::from(&volume),
        iou_angles_deg: IOU_ANGLES_DEG,
        iou,
        projected_area_cm2: ProjectedAreas {
            xy: areas[0] * 1e4,
            xz: areas[1] * 1e4,
            yz: areas[2] * 1e4,
        },
        mirror_iou_yz: modex_kinematics::analysis::workspace::mirror_iou_yz(&points, IOU_PIXEL)?,
        projections,
    })
}

/// Runs E6 and E7; the configuration's robot is the proposed 7-DOF arm.
pub fn run(config: &Config) -> Result<WorkspaceStudy, Error> {
    let model = &config.robot;
    let arm_samples = config.budget.pick(ARM_SAMPLES, 20_000);
    let module_samples = config.budget.pick(MODULE_SAMPLES, 20_000);
    // E6: one module, r = 40 mm and 180 mm; stroke, roll and pitch from the defaults.
    let module40 = single_module(0.040)?;
    let module180 = single_module(0.180)?;
    let rigid = crate::robots::model("rigid-1dof").map_err(Error::Input)?;
    let pitch_only = sample_subset(&module180, &[false, false, true], FIGURE_POINTS, 1)?;
    let shell = sample_subset(&module180, &[false, true, true], FIGURE_POINTS, 2)?;
    let solid = sample_subset(&module180, &[true, true, true], FIGURE_POINTS, 3)?;
    let one_dof = sample_subset(&rigid, &[true], FIGURE_POINTS, 4)?;
    // Shape checks: the arc and the shell lie on the sphere of radius r about the pitch axis
    // point; the cap's polar angle stays within the ±45° pitch limit.
    let pitch_point = DVec3::new(0.0, 0.0, 0.18);
    let sphere_residual = pitch_only
        .iter()
        .chain(&shell)
        .map(|p| ((*p - pitch_point).length() - 0.18).abs())
        .fold(0.0, f64::max);
    let arc_off_plane = pitch_only.iter().map(|p| p.y.abs()).fold(0.0, f64::max);
    let cap_angle = shell
        .iter()
        .map(|p| {
            let d = *p - pitch_point;
            (d.z / d.length()).clamp(-1.0, 1.0).acos().to_degrees()
        })
        .fold(0.0, f64::max);
    let stroke = defaults::STROKE;
    let v40 = volume_with_convergence(&module40, module_samples, MODULE_VOXEL, SEED)?;
    let v180 = volume_with_convergence(&module180, arm_samples, 0.002, SEED)?;
    let analytic = |r: f64| 0.5 * PI * r * r * stroke;
    // Fig. 19's JPL 2-DOF link (r = 180 mm like the module).
    let jpl_link = single_jpl_link()?;
    let jpl_cloud = sample_subset(&jpl_link, &[true, true], FIGURE_POINTS, 5)?;
    let module_iou = rotated_iou(&solid, IOU_PIXEL, 45f64.to_radians())?;
    let jpl_link_iou = rotated_iou(&jpl_cloud, IOU_PIXEL, 45f64.to_radians())?;

    // E7: the two 7-DOF arms.
    let jpl = crate::robots::model("jpl-serpentine").map_err(Error::Input)?;
    let ours = arm("proposed", model, arm_samples)?;
    let theirs = arm("jpl-serpentine", &jpl, arm_samples)?;

    let rel = |v: f64, a: f64| (v - a) / a;
    let shapes_ok =
        sphere_residual < 1e-9 && arc_off_plane < 1e-12 && (cap_angle - 45.0).abs() < 0.5;
    // SPEC check 47: within 5 % of the analytic volume.
    let volume_ok = rel(v40.volume, analytic(0.04)).abs() <= 0.05;
    let symmetric_ok = module_iou > jpl_link_iou && module_iou >= 0.97;
    let smaller_ok = ours.volume.volume_cm3 < theirs.volume.volume_cm3;
    let xy_ok = ours.iou[2] >= 0.97 && ours.iou[2] > theirs.iou[2];
    let yz_ok =
        ours.projected_area_cm2.yz < theirs.projected_area_cm2.yz && ours.mirror_iou_yz >= 0.9;
    let claims = vec![
        Claim::new(
            "E6-shapes",
            "one module's workspace progresses arc (pitch) → hemispherical shell (pitch + roll) → cylinder-like solid (all three) (Fig. 18)",
            verdict::under_assumptions_if(shapes_ok),
            format!(
                "arc and shell lie on the r = 180 mm sphere to {sphere_residual:.1e} m, the arc in the x-z plane to {arc_off_plane:.1e} m; the shell is a cap of half-angle {cap_angle:.2}° (not a full hemisphere); the solid is the cap swept along the 30 mm stroke"
            ),
        ),
        Claim::new(
            "E6-volume",
            "module workspace volume 0.5πr²·stroke (closed form W(1), Reading G)",
            verdict::reproduced_if(volume_ok),
            format!(
                "r = 40 mm: {:.2} cm³ (1 mm voxels, N = {}) vs {:.2} cm³ ({:+.1} %); r = 180 mm: {:.0} cm³ (2 mm voxels, N = {}) vs {:.0} cm³ ({:+.1} %)",
                v40.volume * 1e6,
                v40.samples,
                analytic(0.04) * 1e6,
                100.0 * rel(v40.volume, analytic(0.04)),
                v180.volume * 1e6,
                v180.samples,
                analytic(0.18) * 1e6,
                100.0 * rel(v180.volume, analytic(0.18))
            ),
        ),
        Claim::new(
            "E7-symmetric-module",
            "the 3-DOF module's workspace is symmetric about its axis, a JPL 2-DOF link's is not (Fig. 19)",
            verdict::reproduced_if(symmetric_ok),
            format!(
                "x-y IoU under a 45° rotation (5 mm pixels): module {module_iou:.3}, JPL link {jpl_link_iou:.3}"
            ),
        ),
        Claim::new(
            "E7-smaller",
            "the proposed arm's workspace is smaller than the JPL serpentine arm's",
            verdict::reproduced_if(smaller_ok),
            format!(
                "{:.0} cm³ vs {:.0} cm³ (5 mm voxels, N = {arm_samples}; converged: {} / {}; the JPL volume still grows with N: {:.0} at 2N)",
                ours.volume.volume_cm3,
                theirs.volume.volume_cm3,
                ours.volume.converged,
                theirs.volume.converged,
                theirs.volume.volume_2n_cm3
            ),
        ),
        Claim::new(
            "E7-xy",
            "the x-y projections are similar and elliptic, but only the proposed one is fully symmetric about z",
            verdict::under_assumptions_if(xy_ok),
            format!(
                "IoU at 15/30/45°: proposed {:.3}/{:.3}/{:.3}, JPL {:.3}/{:.3}/{:.3}; the proposed projection is a disc (exactly axisymmetric: ξ2 rotates about z0), so 'elliptic' can only describe the JPL one; x-y areas {:.0} vs {:.0} cm²",
                ours.iou[0],
                ours.iou[1],
                ours.iou[2],
                theirs.iou[0],
                theirs.iou[1],
                theirs.iou[2],
                ours.projected_area_cm2.xy,
                theirs.projected_area_cm2.xy
            ),
        ),
        Claim::new(
            "E7-yz",
            "the proposed y-z projection is smaller but generally symmetric",
            verdict::reproduced_if(yz_ok),
            format!(
                "y-z areas {:.0} vs {:.0} cm²; mirror IoU (y → −y, 5 mm pixels) proposed {:.3}, JPL {:.3}",
                ours.projected_area_cm2.yz,
                theirs.projected_area_cm2.yz,
                ours.mirror_iou_yz,
                theirs.mirror_iou_yz
            ),
        ),
    ];
    Ok(WorkspaceStudy {
        seed: SEED,
        module: ModuleWorkspace {
            r40: ModuleVolume {
                volume: VolumeSummary::from(&v40),
                analytic_cm3: analytic(0.04) * 1e6,
            },
            r180: ModuleVolume {
                volume: VolumeSummary::from(&v180),
                analytic_cm3: analytic(0.18) * 1e6,
            },
            sphere_residual_m: sphere_residual,
            arc_off_plane_m: arc_off_plane,
            cap_half_angle_deg: cap_angle,
            iou45_module: module_iou,
            iou45_jpl_link: jpl_link_iou,
        },
        proposed: ours,
        jpl: theirs,
        settings: WorkspaceSettings {
            arm_samples,
            arm_voxel_m: ARM_VOXEL,
            figure_pixel_m: FIGURE_PIXEL,
            area_pixel_m: AREA_PIXEL,
            iou_pixel_m: IOU_PIXEL,
        },
        claims,
        views: views(
            &module_description(0.180),
            &pitch_only,
            &shell,
            &solid,
            config.budget,
        )?,
        clouds: ModuleClouds {
            one_dof,
            pitch_only,
            shell,
            solid,
            jpl_link: jpl_cloud,
        },
    })
}

/// Adds `description`'s robot at home moved by `offset`, with `cloud` (its own frame) moved
/// the same, to `view`; `names` are the track's label and group, `style` the cloud's CSS
/// colour and point size (m).
fn with_cloud(
    view: &mut crate::view::View,
    names: (&str, &str),
    description: &RobotDescription,
    offset: DVec3,
    cloud: &[DVec3],
    style: (&str, f64),
) -> Result<(), Error> {
    let placed = crate::view::placed(description, offset)?;
    let home = vec![0.0; placed.nq()];
    view.add_track(crate::view::still_track(names.0, names.1, &placed, &home)?)?;
    view.add_cloud(crate::view::PointCloud {
        name: names.0.into(),
        points: cloud.iter().map(|p| *p + offset).collect(),
        colour: style.0.into(),
        size: style.1,
    });
    Ok(())
}

/// Points per workspace cloud in the 3-D views (a subsample: the view stays a few MB).
const VIEW_POINTS: usize = 15_000;

/// The two 3-D views: the proposed arm and the JPL serpentine arm side by side, each with its
/// seeded workspace cloud (E7), and the r = 180 mm module's arc, shell and solid (Fig. 18).
fn views(
    module: &RobotDescription,
    arc: &[DVec3],
    shell: &[DVec3],
    solid: &[DVec3],
    budget: crate::reproduce::Budget,
) -> Result<Vec<ExperimentView>, Error> {
    let points = budget.pick(VIEW_POINTS, 3_000);
    let mut arms = crate::view::View::new(
        "E7: the proposed 7-DOF arm and the JPL serpentine arm, with their workspaces",
    );
    let ours = crate::robots::resolve("dissertation-7dof").map_err(Error::Input)?;
    let jpl = crate::robots::resolve("jpl-serpentine").map_err(Error::Input)?;
    let ours_model = Model::from_description(&ours)?;
    let jpl_model = Model::from_description(&jpl)?;
    // Side by side along x, a reach apart.
    let gap = 1.1 * (ours_model.reach_bound() + jpl_model.reach_bound());
    for (label, description, model, offset, colour) in [
        (
            "proposed 7-DOF arm",
            &ours,
            &ours_model,
            DVec3::ZERO,
            "#3b6fb6",
        ),
        (
            "JPL serpentine arm",
            &jpl,
            &jpl_model,
            DVec3::new(gap, 0.0, 0.0),
            "#c07a2c",
        ),
    ] {
        let cloud = sample_tool_positions(model, points, SEED)?;
        with_cloud(
            &mut arms,
            (label, "the two arms"),
            description,
            offset,
            &cloud,
            (colour, 0.002),
        )?;
    }
    arms.note(format!(
        "each cloud: {points} tool positions of seeded uniform joint samples (seed {SEED})"
    ));
    let mut module_view = crate::view::View::new(
        "E6: one module's workspace, r = 180 mm: pitch → arc, + roll → shell, + extension → solid (Fig. 18)",
    );
    for (k, (label, cloud, colour)) in [
        ("pitch only: an arc", arc, "#b5485e"),
        ("pitch and roll: a shell", shell, "#2a9aa8"),
        ("all three joints: a solid", solid, "#3a9a5b"),
    ]
    .into_iter()
    .enumerate()
    {
        let offset = DVec3::new(0.45 * k as f64, 0.0, 0.0);
        let cloud: Vec<DVec3> = cloud.iter().take(points).copied().collect();
        with_cloud(
            &mut module_view,
            (label, "arc, shell, solid"),
            module,
            offset,
            &cloud,
            (colour, 0.0015),
        )?;
    }
    Ok(vec![
        ExperimentView {
            name: "arms",
            caption: "the proposed 7-DOF arm and the JPL serpentine arm at home, each with a subsample of its workspace cloud (E7, Fig. 20)".into(),
            view: arms,
        },
        ExperimentView {
            name: "module",
            caption: "one r = 180 mm module: pitch sweeps an arc, roll turns it into a shell, the extension fills the solid (E6, Fig. 18)".into(),
            view: module_view,
        },
    ])
}

impl Outcome for WorkspaceStudy {
    const NAME: &'static str = "workspace";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn views(&self) -> &[ExperimentView] {
        &self.views
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        let c = &self.clouds;
        grid_panels(
            &dir.join("fig18_module_workspace.svg"),
            "Fig. 18: 1-DOF link vs 3-DOF link (r = 180 mm, stroke 30 mm, pitch ±45°)",
            &[
                cloud("(a) 1-DOF link: pitch only (arc)", &c.one_dof, Plane::Xz)?,
                cloud("(a') 3-DOF link, pitch only", &c.pitch_only, Plane::Xz)?,
                cloud("(b) pitch + roll: spherical cap", &c.shell, Plane::Xz)?,
                cloud("(c) all three: solid", &c.solid, Plane::Xz)?,
                cloud("(b) top view", &c.shell, Plane::Xy)?,
                cloud("(c) top view", &c.solid, Plane::Xy)?,
            ],
            3,
        )?;
        grid_panels(
            &dir.join("fig19_module_vs_jpl_link.svg"),
            "Fig. 19: 3-DOF module (symmetric) vs JPL 2-DOF link (asymmetric), r = 180 mm",
            &[
                cloud("3-DOF module, top view", &c.solid, Plane::Xy)?,
                cloud("JPL 2-DOF link, top view", &c.jpl_link, Plane::Xy)?,
                cloud("3-DOF module, x-z", &c.solid, Plane::Xz)?,
                cloud("JPL 2-DOF link, x-z", &c.jpl_link, Plane::Xz)?,
            ],
            2,
        )?;
        let (ours, theirs) = (&self.proposed, &self.jpl);
        let planes = ["x-y", "x-z", "y-z"];
        let mut panels = Vec::new();
        for (k, p) in planes.iter().enumerate() {
            panels.push(grid(
                &format!("({}) JPL serpentine, {p}", ["a", "b", "c"][k]),
                &theirs.projections[k],
            ));
        }
        for (k, p) in planes.iter().enumerate() {
            panels.push(grid(
                &format!("({}) proposed arm, {p}", ["d", "e", "f"][k]),
                &ours.projections[k],
            ));
        }
        grid_panels(
            &dir.join("fig20_projections.svg"),
            "Fig. 20: workspace projections (N = 1e6, 2 mm pixels)",
            &panels,
            3,
        )?;
        let mut csv = String::from(
            "arm,volume_cm3,volume_2n_cm3,volume_half_voxel_cm3,converged,iou_15,iou_30,iou_45,area_xy_cm2,area_xz_cm2,area_yz_cm2,mirror_iou_yz\n",
        );
        for a in [ours, theirs] {
            let _ = writeln!(
                csv,
                "{},{:.3},{:.3},{:.3},{},{:.5},{:.5},{:.5},{:.3},{:.3},{:.3},{:.5}",
                a.name,
                a.volume.volume_cm3,
                a.volume.volume_2n_cm3,
                a.volume.volume_half_voxel_cm3,
                a.volume.converged,
                a.iou[0],
                a.iou[1],
                a.iou[2],
                a.projected_area_cm2.xy,
                a.projected_area_cm2.xz,
                a.projected_area_cm2.yz,
                a.mirror_iou_yz
            );
        }
        write_atomic(&dir.join("arms.csv"), csv.as_bytes())?;
        let mut report = String::from(
            "# E6–E7 — workspaces (Figs. 18–20)\n\n| arm | volume (cm³, N) | at 2N | at h/2 | converged | IoU 15/30/45° | areas xy/xz/yz (cm²) |\n|---|---|---|---|---|---|---|\n",
        );
        for a in [ours, theirs] {
            let _ = writeln!(
                report,
                "| {} | {:.0} | {:.0} | {:.0} | {} | {:.3}/{:.3}/{:.3} | {:.0}/{:.0}/{:.0} |",
                a.name,
                a.volume.volume_cm3,
                a.volume.volume_2n_cm3,
                a.volume.volume_half_voxel_cm3,
                a.volume.converged,
                a.iou[0],
                a.iou[1],
                a.iou[2],
                a.projected_area_cm2.xy,
                a.projected_area_cm2.xz,
                a.projected_area_cm2.yz
            );
        }
        let m = &self.module;
        let _ = writeln!(
            report,
            "\nSingle module (stroke 30 mm): r = 40 mm {:.2} cm³ vs analytic {:.2}; r = 180 mm {:.0} vs {:.0}.\nFigures: `fig18_module_workspace.svg`, `fig19_module_vs_jpl_link.svg`, `fig20_projections.svg`.",
            m.r40.volume.volume_cm3,
            m.r40.analytic_cm3,
            m.r180.volume.volume_cm3,
            m.r180.analytic_cm3
        );
        write_atomic(&dir.join("report.md"), report.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E6–E7 at the full sample counts (check 47 needs them): the module's arc and cap lie on their sphere, its volume is
    /// within SPEC check 47's 5 % of 0.5πr²·stroke, it is axisymmetric where a JPL link is
    /// not, and every verdict is the one its numbers give.
    #[test]
    fn e6_e7_shapes_volumes_and_symmetry() {
        let r = run(&Config::new(Budget::Full).unwrap()).unwrap();
        let m = &r.module;
        assert!(m.sphere_residual_m < 1e-9 && m.arc_off_plane_m < 1e-12);
        assert!(
            (m.cap_half_angle_deg - 45.0).abs() < 0.5,
            "{}",
            m.cap_half_angle_deg
        );
        let rel = (m.r40.volume.volume_cm3 - m.r40.analytic_cm3) / m.r40.analytic_cm3;
        assert!(rel.abs() <= 0.05, "r = 40 mm volume off by {rel}");
        assert!(m.iou45_module > m.iou45_jpl_link);
        assert_eq!(r.settings.arm_samples, ARM_SAMPLES);
        assert_eq!(r.proposed.projections.len(), 3);
        assert_eq!(r.clouds.solid.len(), FIGURE_POINTS);
        let verdict = |id: &str| r.claims.iter().find(|c| c.id == id).unwrap().verdict;
        assert_eq!(verdict("E6-volume"), Verdict::Reproduced);
        assert_eq!(
            verdict("E7-smaller") == Verdict::Reproduced,
            r.proposed.volume.volume_cm3 < r.jpl.volume.volume_cm3
        );
        for a in [&r.proposed, &r.jpl] {
            assert!(a.iou.iter().all(|x| (0.0..=1.0).contains(x)), "{:?}", a.iou);
            assert!(a.projected_area_cm2.xy > 0.0 && a.mirror_iou_yz <= 1.0);
        }
    }
}
