//! Bindings of the engine's geometry module: the robot + environment scene of distance queries.

use std::sync::{Arc, Mutex};

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use safeplan::batch::check_batch;
use safeplan::geometry::{
    distance_batch_each, plane_distance, robot_distance, robot_distance_brute_force, self_distance,
    DistanceQuery, DistanceScratch, Environment, Excluded, Human, HumanRegion, Obstacle, RobotGeometry,
    Shape, SphereTree, SupportPlane, TreeBudget, TreeSettings,
};
use safeplan::kinematics::{forward_kinematics_into, Frames};
use safeplan::math::{Pose, Vec3};
use safeplan::robot::Robot;
use safeplan::Error;

use crate::convert::{detached, guard, q_batch, zeros, QBatch, RealArray};
use crate::distance_result::{region_offsets, Columns, PyDistanceResult, Row, Values};
use crate::robot::PyRobot;

/// A primitive as Python passes it: (kind, values) with kind "sphere" [cx cy cz r],
/// "capsule" [ax ay az bx by bz r], "box" [cx cy cz hx hy hz r00 .. r22] (half extents [m]) or
/// "cylinder" [cx cy cz radius half_height r00 .. r22] (axis: the rotation's third column).
type ShapeArgs = (String, Vec<f64>);
/// A named object: (name, primitives).
type ObjectArgs = (String, Vec<ShapeArgs>);
/// A person: (name, regions, centre of mass [m], named points [m]).
type HumanArgs = (String, Vec<ObjectArgs>, [f64; 3], Vec<(String, [f64; 3])>);

fn shape(args: &ShapeArgs, field: &str) -> Result<Shape, Error> {
    let (kind, v) = args;
    let want = match kind.as_str() {
        "sphere" => 4,
        "capsule" => 7,
        "box" => 15,
        "cylinder" => 14,
        other => return Err(Error::scene(field, other, "expected 'sphere', 'capsule', 'box' or 'cylinder'")),
    };
    if v.len() != want {
        return Err(Error::scene(
            field,
            format!("{} values", v.len()),
            format!("a {kind} takes {want} values"),
        ));
    }
    let p = |i: usize| -> Vec3 { [v[i], v[i + 1], v[i + 2]] };
    let s = match kind.as_str() {
        "sphere" => Shape::Sphere { center: p(0), radius: v[3] },
        "capsule" => Shape::Capsule { a: p(0), b: p(3), radius: v[6] },
        "cylinder" => {
            Shape::Cylinder { pose: Pose::new([p(5), p(8), p(11)], p(0)), radius: v[3], half_height: v[4] }
        }
        _ => Shape::Cuboid { pose: Pose::new([p(6), p(9), p(12)], p(0)), half_extents: p(3) },
    };
    s.validate(field)?;
    Ok(s)
}

fn shapes(list: &[ShapeArgs], field: &str) -> Result<Vec<Shape>, Error> {
    list.iter().enumerate().map(|(i, s)| shape(s, &format!("{field}[{i}]"))).collect()
}

fn human(args: &HumanArgs, settings: &TreeSettings) -> Result<Human, Error> {
    let (name, regions, com, points) = args;
    let regions = regions
        .iter()
        .map(|(r, s)| HumanRegion::from_shapes(r.clone(), &shapes(s, &format!("{name}.{r}"))?, settings))
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(Human { name: name.clone(), regions, com: *com, points: points.clone() })
}

/// Counts every obstacle's and body region's balls, each against its own cap and all against
/// one scene budget, before any hierarchy is built: many objects, each within its cap, are
/// refused together past `MAX_SCENE_BALLS`.
fn scene_budget(
    obstacles: &[ObjectArgs],
    humans: &[HumanArgs],
    settings: &TreeSettings,
) -> Result<(), Error> {
    let mut scene = TreeBudget::scene();
    let mut charge = |what: &str, args: &[ShapeArgs]| -> Result<(), Error> {
        let shapes = shapes(args, what)?;
        TreeBudget::new().charge_shapes(what, &shapes, settings)?;
        scene.charge_shapes(&format!("the scene, up to {what},"), &shapes, settings)
    };
    for (name, s) in obstacles {
        charge(name, s)?;
    }
    for (human, regions, _, _) in humans {
        for (region, s) in regions {
            charge(&format!("{human}.{region}"), s)?;
        }
    }
    Ok(())
}

fn geometry(
    robot: &Robot,
    settings: &TreeSettings,
    link_spheres: Option<Vec<Vec<[f64; 4]>>>,
) -> Result<RobotGeometry, Error> {
    match link_spheres {
        None => RobotGeometry::from_robot(robot, settings),
        Some(sets) => {
            let sets = sets
                .into_iter()
                .map(|s| s.into_iter().map(|b| ([b[0], b[1], b[2]], b[3])).collect())
                .collect();
            RobotGeometry::from_link_spheres(robot, sets)
        }
    }
}

/// The robot, its sphere hierarchies and its environment (obstacles, people), as the planner
/// sees them. Immutable; every method that takes q accepts (dof,) or (N, dof).
#[pyclass(name = "CoreScene", module = "safeplan._core", frozen)]
pub struct CoreScene {
    pub robot: Arc<Robot>,
    pub geometry: Arc<RobotGeometry>,
    pub environment: Arc<Environment>,
    /// The support plane under the base, when the scene has one.
    pub floor: Option<SupportPlane>,
    /// Where each person's regions start in `object_id` order.
    offsets: Vec<usize>,
    /// Buffers of one-configuration queries, kept between calls (one per thread at a time).
    spare: Mutex<Vec<OneQuery>>,
}

/// What a one-configuration query writes into: the frames of forward kinematics and the
/// distance query's scratch, allocated once and reused.
struct OneQuery {
    frames: Frames,
    scratch: DistanceScratch,
}

/// A zeroed result column of `n` values, allocated by numpy (`MemoryError` when it does not fit).
fn column<T: numpy::Element>(py: Python<'_>, n: usize) -> PyResult<Bound<'_, PyArray1<T>>> {
    Ok(zeros::<T>(py, &[n])?.cast_into::<PyArray1<T>>()?)
}

/// Runs `query` over the batch `b` and writes every result into fresh (N,) numpy arrays, in
/// one pass over the results with the GIL released (the hot batched path).
fn columns(
    py: Python<'_>,
    b: &QBatch,
    scene: (&Robot, &RobotGeometry, &Environment),
    excluded: &Excluded,
    query: DistanceQuery,
) -> PyResult<Columns> {
    let (robot, geometry, env) = scene;
    let n = b.n;
    // Zeroed, not uninitialised: no Rust slice ever covers uninitialised memory (calloc's
    // fresh pages cost no more than the writes below would).
    let distance = column::<f64>(py, n)?;
    let collision = column::<bool>(py, n)?;
    let ints = [(); 7].map(|_| column::<i32>(py, n));
    let [i0, i1, i2, i3, i4, i5, i6] = ints;
    let ints = [i0?, i1?, i2?, i3?, i4?, i5?, i6?];
    {
        let (mut dw, mut cw) = (distance.readwrite(), collision.readwrite());
        let mut iw: Vec<_> = ints.iter().map(|a| a.readwrite()).collect();
        let (ds, cs) = (dw.as_slice_mut()?, cw.as_slice_mut()?);
        let mut is: Vec<&mut [i32]> = Vec::with_capacity(7);
        for w in iw.iter_mut() {
            is.push(w.as_slice_mut()?);
        }
        let offsets = region_offsets(env);
        let values = &b.values;
        detached(py, || {
            distance_batch_each(robot, geometry, env, excluded, values, query, |i, d| {
                let row = Row::of(&d, &offsets);
                ds[i] = row.distance;
                cs[i] = row.collision;
                for (column, value) in is.iter_mut().zip(row.ints) {
                    column[i] = value;
                }
            })
        })?;
    }
    Ok(Columns { distance: distance.unbind(), collision: collision.unbind(), ints: ints.map(Bound::unbind) })
}

impl CoreScene {
    /// Runs `query` for the one configuration `q`, with the GIL held (the query is shorter
    /// than releasing and taking back the GIL), no numpy array made, and buffers reused: the
    /// same forward kinematics and query as a batch's configuration past its last full block
    /// of lanes, so the same answer bit for bit.
    fn one_row(&self, excluded: &Excluded, q: &[f64], query: DistanceQuery) -> PyResult<Row> {
        let (robot, geometry, env) = (&*self.robot, &*self.geometry, &*self.environment);
        let spare = self.spare.lock().ok().and_then(|mut s| s.pop());
        let mut one = spare.unwrap_or_else(|| OneQuery {
            frames: Frames::new(robot),
            scratch: DistanceScratch::new(geometry),
        });
        let row = guard(|| {
            check_batch(robot, q)?;
            excluded.validate(env)?;
            forward_kinematics_into(robot, q, &mut one.frames);
            let (poses, scratch) = (&one.frames.links[1..], &mut one.scratch);
            let d = match query {
                DistanceQuery::Hierarchical => robot_distance(geometry, poses, env, excluded, scratch),
                DistanceQuery::BruteForce => {
                    robot_distance_brute_force(geometry, poses, env, excluded, scratch)
                }
                DistanceQuery::SelfDistance => self_distance(geometry, poses, scratch),
            };
            Ok(Row::of(&d, &self.offsets))
        })?;
        if let Ok(mut s) = self.spare.lock() {
            s.push(one);
        }
        Ok(row)
    }
}

impl CoreScene {
    fn query(
        &self,
        py: Python<'_>,
        q: RealArray<'_>,
        excluded_regions: Vec<(usize, String)>,
        query: DistanceQuery,
    ) -> PyResult<PyDistanceResult> {
        let b = q_batch(&q, self.robot.dof(), "q")?;
        let scene = (&*self.robot, &*self.geometry, &*self.environment);
        let ex = Excluded::from_list(excluded_regions);
        let values = if b.single {
            Values::One(self.one_row(&ex, &b.values, query)?)
        } else {
            Values::Many(columns(py, &b, scene, &ex, query)?)
        };
        Ok(PyDistanceResult::new(values, self.robot.clone(), self.environment.clone()))
    }
}

#[pymethods]
impl CoreScene {
    /// A scene from a robot, obstacles [(name, [(kind, values)])] and people
    /// [(name, regions, com, points)], with `levels` levels per hierarchy and capsules of
    /// `link_radius` [m] along links without collision geometry; `link_spheres` (one list of
    /// [x, y, z, r] per link, link frame [m]) replaces the generated robot hierarchies;
    /// `floor` is the height [m] of the support plane under the base (the half-space below it
    /// is an obstacle to the planners), None for none; `allowed_contacts` lists (obstacle,
    /// link) names allowed to touch, never measured against each other
    /// (`Environment::allow_contacts`: a URDF link merged into a moving link stands for the
    /// collision primitives it gave that link).
    #[new]
    #[pyo3(signature = (robot, obstacles = Vec::new(), humans = Vec::new(), levels = safeplan::geometry::tree_settings::DEFAULT_LEVELS, link_radius = safeplan::geometry::tree_settings::DEFAULT_LINK_RADIUS, link_spheres = None, floor = None, allowed_contacts = Vec::new()))]
    #[allow(clippy::too_many_arguments)] // a Python signature with keyword defaults
    fn new(
        robot: &PyRobot,
        obstacles: Vec<ObjectArgs>,
        humans: Vec<HumanArgs>,
        levels: usize,
        link_radius: f64,
        link_spheres: Option<Vec<Vec<[f64; 4]>>>,
        floor: Option<f64>,
        allowed_contacts: Vec<(String, String)>,
    ) -> PyResult<Self> {
        guard(|| {
            let settings = TreeSettings { levels, link_radius };
            settings.validate()?;
            scene_budget(&obstacles, &humans, &settings)?;
            let obstacles = obstacles
                .iter()
                .map(|(name, s)| Obstacle::from_shapes(name.clone(), &shapes(s, name)?, &settings))
                .collect::<Result<Vec<_>, Error>>()?;
            let humans = humans.iter().map(|h| human(h, &settings)).collect::<Result<Vec<_>, Error>>()?;
            let mut environment = Environment::new(obstacles, humans)?;
            // Explicit balls replace the URDF's primitives, so a URDF link's share of its moving
            // link cannot be told apart: its name allows the whole moving link, never nothing.
            if link_spheres.is_some() {
                environment.allow_contacts_whole_links(
                    &robot.inner,
                    &allowed_contacts,
                    "allowed_contacts",
                )?;
            } else {
                environment.allow_contacts(&robot.inner, &allowed_contacts, "allowed_contacts")?;
            }
            let geometry = geometry(&robot.inner, &settings, link_spheres)?;
            let floor = floor.map(|z| SupportPlane::new(z, &robot.inner, &geometry)).transpose()?;
            Ok(CoreScene {
                robot: robot.inner.clone(),
                floor,
                geometry: Arc::new(geometry),
                offsets: region_offsets(&environment),
                environment: Arc::new(environment),
                spare: Mutex::new(Vec::new()),
            })
        })
    }

    /// Robot-environment distance by branch and bound, as a `DistanceResult`: numpy scalars
    /// for one configuration (dof,), (N,) columns for a batch (integers are int32, which
    /// halves the memory a large batch returns); `excluded` lists (human index, region name)
    /// pairs that are not obstacles.
    #[pyo3(signature = (q, excluded = Vec::new()))]
    fn distance<'py>(
        &self,
        py: Python<'py>,
        q: RealArray<'py>,
        excluded: Vec<(usize, String)>,
    ) -> PyResult<PyDistanceResult> {
        self.query(py, q, excluded, DistanceQuery::Hierarchical)
    }

    /// The same as `distance`, by brute force over the finest balls (the reference).
    #[pyo3(signature = (q, excluded = Vec::new()))]
    fn distance_brute_force<'py>(
        &self,
        py: Python<'py>,
        q: RealArray<'py>,
        excluded: Vec<(usize, String)>,
    ) -> PyResult<PyDistanceResult> {
        self.query(py, q, excluded, DistanceQuery::BruteForce)
    }

    /// Distance between non-adjacent links (`self_pairs`); `other_link` is the second link.
    fn self_distance<'py>(&self, py: Python<'py>, q: RealArray<'py>) -> PyResult<PyDistanceResult> {
        self.query(py, q, Vec::new(), DistanceQuery::SelfDistance)
    }

    /// Balls of every link at `level` for one configuration, world frame: (M, 4) [x y z r]
    /// and the link index of each row.
    #[pyo3(signature = (q, level = 0))]
    fn link_spheres<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        level: usize,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Vec<usize>)> {
        guard(|| self.robot.check_q(&q, "q"))?;
        let mut frames = Frames::new(&self.robot);
        forward_kinematics_into(&self.robot, &q, &mut frames);
        let (mut rows, mut links) = (Vec::new(), Vec::new());
        for (l, tree) in self.geometry.links.iter().enumerate() {
            let Some(tree) = tree else { continue };
            for n in tree.level(level) {
                let c = frames.links[l + 1].transform_point(n.center);
                rows.extend_from_slice(&[c[0], c[1], c[2], n.radius]);
                links.push(l);
            }
        }
        Ok((balls(py, rows)?, links))
    }

    /// Balls of every obstacle and body region at `level`, world frame: (M, 4) [x y z r] and
    /// a label per row ("table", "person/right_hand").
    #[pyo3(signature = (level = 0))]
    fn object_spheres<'py>(
        &self,
        py: Python<'py>,
        level: usize,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Vec<String>)> {
        let env = &self.environment;
        let mut trees: Vec<(String, &SphereTree)> =
            env.obstacles.iter().map(|o| (o.name.clone(), &o.tree)).collect();
        for h in &env.humans {
            trees.extend(h.regions.iter().map(|r| (format!("{}/{}", h.name, r.name), &r.tree)));
        }
        let (mut rows, mut labels) = (Vec::new(), Vec::new());
        for (label, tree) in trees {
            for n in tree.level(level) {
                rows.extend_from_slice(&[n.center[0], n.center[1], n.center[2], n.radius]);
                labels.push(label.clone());
            }
        }
        Ok((balls(py, rows)?, labels))
    }

    /// Link names, base to tip.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.geometry.link_names.clone()
    }

    /// (obstacle, link) pairs allowed to touch, the link names as given, in order, leaving out
    /// names that allowed nothing (`Environment::allowed_contacts`).
    #[getter]
    fn allowed_contacts(&self) -> Vec<(String, String)> {
        self.environment.allowed_contacts()
    }

    /// Obstacle names, in `obstacle` index order.
    #[getter]
    fn obstacle_names(&self) -> Vec<String> {
        self.environment.obstacles.iter().map(|o| o.name.clone()).collect()
    }

    /// (person name, region names) per person.
    #[getter]
    fn human_regions(&self) -> Vec<(String, Vec<String>)> {
        self.environment
            .humans
            .iter()
            .map(|h| (h.name.clone(), h.regions.iter().map(|r| r.name.clone()).collect()))
            .collect()
    }

    /// Signed distance from the robot at q (dof,) to the support plane [m] (negative: below
    /// it) and the closest link; None without a floor.
    fn floor_distance(&self, q: Vec<f64>) -> PyResult<Option<(f64, usize)>> {
        let Some(floor) = &self.floor else { return Ok(None) };
        guard(|| {
            self.robot.check_configuration(&q, "q")?;
            let mut frames = Frames::new(&self.robot);
            forward_kinematics_into(&self.robot, &q, &mut frames);
            Ok(Some(plane_distance(&self.geometry, &frames.links[1..], floor)))
        })
    }

    /// Height of the support plane [m], None without one.
    #[getter]
    fn floor(&self) -> Option<f64> {
        self.floor.as_ref().map(|f| f.height)
    }

    /// Links checked against the support plane (empty without one).
    #[getter]
    fn floor_links(&self) -> Vec<usize> {
        self.floor.as_ref().map_or_else(Vec::new, |f| f.checked_links.clone())
    }

    /// Link pairs checked by `self_distance`.
    #[getter]
    fn self_pairs(&self) -> Vec<(usize, usize)> {
        self.geometry.self_pairs.clone()
    }

    /// Deepest level of the robot's hierarchies.
    #[getter]
    fn max_level(&self) -> usize {
        self.geometry.max_level()
    }

    /// Number of finest balls: (robot, environment).
    #[getter]
    fn leaf_counts(&self) -> (usize, usize) {
        let robot = self.geometry.links.iter().flatten().map(|t| t.leaves().count()).sum();
        let env = &self.environment;
        let obstacles: usize = env.obstacles.iter().map(|o| o.tree.leaves().count()).sum();
        let people: usize = env.humans.iter().flat_map(|h| &h.regions).map(|r| r.tree.leaves().count()).sum();
        (robot, obstacles + people)
    }

    fn __repr__(&self) -> String {
        format!(
            "CoreScene(robot={:?}, obstacles={}, humans={})",
            self.robot.name,
            self.environment.obstacles.len(),
            self.environment.humans.len()
        )
    }
}

fn balls(py: Python<'_>, rows: Vec<f64>) -> PyResult<Bound<'_, PyArrayDyn<f64>>> {
    let m = rows.len() / 4;
    PyArray1::from_vec(py, rows).reshape(vec![m, 4])
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CoreScene>()?;
    m.add_class::<PyDistanceResult>()
}
