//! Parameter sweeps: any scene parameter over a range, several seeds per point, all points
//! and seeds in parallel (rayon) with results that do not depend on the thread count (every
//! run is independent and seeded from its point and seed index; results are gathered in
//! order).

use crate::error::{Error, Result};
use crate::observe::OnFirst;
use crate::observe::layers::{LayerBlock, Layers};
use crate::scene::Scene;
use rayon::prelude::*;

/// Short names for common parameters; anything else is a dotted path into the scene's TOML
/// (`drive.amplitude`, `model.k`, `species.1.count`, ...).
pub const ALIASES: [(&str, &str); 8] = [
    ("amplitude", "drive.amplitude"),
    ("frequency_hz", "drive.frequency_hz"),
    ("omega", "drive.omega"),
    ("tooth_height", "base.tooth_height"),
    ("asymmetry", "base.asymmetry"),
    ("teeth", "base.teeth"),
    ("count", "species.0.count"),
    ("lambda", "box.width"),
];

/// The scene with one numeric parameter set. `lambda` (box width Λ) keeps the tooth width by
/// setting the number of teeth to Λ / w; `frequency_hz` and `omega` each clear the other.
pub fn set_param(scene: &Scene, param: &str, value: f64) -> Result<Scene> {
    set_value(scene, param, SetValue::Number(value), "--vary")
}

/// A value for [`set_value`]: a number (kept an integer where the field is one) or any TOML
/// value (strings, booleans).
#[derive(Clone, Debug, PartialEq)]
pub enum SetValue {
    Number(f64),
    Toml(toml::Value),
}

/// `PATH=VALUE` of `ratchet run --set`: VALUE is read as TOML (`true`, `2.5`, `"mirror"`),
/// and as a bare string if that fails (`mirror`).
pub fn parse_assignment(spec: &str) -> Result<(String, SetValue), String> {
    let (path, value) = spec.split_once('=').ok_or_else(|| "PATH=VALUE".to_string())?;
    let value = value.trim();
    let parsed: Option<toml::Value> = toml::from_str::<toml::Table>(&format!("v = {value}")).ok().and_then(|mut t| t.remove("v"));
    let v = match parsed {
        Some(toml::Value::Integer(i)) => SetValue::Number(i as f64),
        Some(toml::Value::Float(f)) => SetValue::Number(f),
        Some(other) => SetValue::Toml(other),
        None => SetValue::Toml(toml::Value::String(value.to_string())),
    };
    Ok((path.trim().to_string(), v))
}

/// The scene with a parameter (alias or dotted path) set to a value; `option` names the
/// command-line option in errors.
pub fn set_value(scene: &Scene, param: &str, value: SetValue, option: &str) -> Result<Scene> {
    let path = ALIASES.iter().find(|a| a.0 == param).map_or(param, |a| a.1);
    let shown = match &value {
        SetValue::Number(x) => x.to_string(),
        SetValue::Toml(t) => t.to_string(),
    };
    let mut v = toml::Value::try_from(scene).map_err(|e| Error::input("scene", e, "a serialisable scene"))?;
    set_path(&mut v, path, &value).map_err(|allowed| Error::input(format!("{option} {param}"), &shown, allowed))?;
    let root = v.as_table_mut().expect("a scene is a table");
    let drive = root.entry("drive").or_insert_with(|| toml::Value::Table(Default::default()));
    if let Some(d) = drive.as_table_mut() {
        match path {
            "drive.frequency_hz" => {
                d.remove("omega");
            }
            "drive.omega" => {
                d.remove("frequency_hz");
            }
            _ => {}
        }
    }
    if let ("lambda", SetValue::Number(value)) = (param, &value) {
        let w = scene.container.width / scene.base.teeth as f64;
        let teeth = (value / w).round().max(1.0) as i64;
        let base = root.entry("base").or_insert_with(|| toml::Value::Table(Default::default()));
        base.as_table_mut().expect("table").insert("teeth".into(), toml::Value::Integer(teeth));
    }
    let s: Scene = v.try_into().map_err(|e: toml::de::Error| Error::input(format!("{option} {param}"), &shown, e.message().replace('\n', " ")))?;
    s.validate()?;
    Ok(s)
}

fn set_path(v: &mut toml::Value, path: &str, value: &SetValue) -> Result<(), String> {
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    let new = match (value, t.get(*part)) {
                        (SetValue::Number(x), Some(toml::Value::Integer(_))) => {
                            if x.fract() != 0.0 {
                                return Err(format!("an integer for {path}"));
                            }
                            toml::Value::Integer(*x as i64)
                        }
                        (SetValue::Number(x), Some(toml::Value::Float(_)) | None) => toml::Value::Float(*x),
                        (SetValue::Number(_), Some(_)) => return Err(format!("{path} is not a number")),
                        (SetValue::Toml(t), _) => t.clone(),
                    };
                    t.insert(part.to_string(), new);
                    return Ok(());
                }
                t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(Default::default()))
            }
            toml::Value::Array(a) => {
                let idx: usize = part.parse().map_err(|_| format!("an index into {path}"))?;
                let n = a.len();
                a.get_mut(idx).ok_or_else(|| format!("an index below {n} in {path}"))?
            }
            _ => return Err(format!("a path into the scene, not {path}")),
        };
    }
    Err(format!("a parameter path, not {path}"))
}

/// START:STOP:STEP, inclusive of STOP (to within a tenth of a step).
pub fn parse_range(spec: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = spec.split(':').collect();
    let nums: Vec<f64> = parts
        .iter()
        .map(|p| p.trim().parse::<f64>().map_err(|_| format!("`{p}` is not a number")))
        .collect::<Result<_, _>>()?;
    let (a, b, h) = match nums.as_slice() {
        [a, b, h] => (*a, *b, *h),
        [a] => (*a, *a, 1.0),
        _ => return Err("START:STOP:STEP".into()),
    };
    if !(a.is_finite() && b.is_finite() && h.is_finite()) || h <= 0.0 || b < a {
        return Err("finite START ≤ STOP and STEP > 0".into());
    }
    let n = ((b - a) / h + 0.1).floor() as usize + 1;
    if n > 10_000 {
        return Err("at most 10000 points".into());
    }
    Ok((0..n).map(|i| a + i as f64 * h).collect())
}

/// One run's results.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// (mean, block SE) of ⟨v⟩ per species.
    pub v: Vec<(f64, f64)>,
    /// Number of layers L.
    pub layers: f64,
    /// ⟨v_L⟩, ⟨m_L⟩ over the window, and block by block.
    pub by_layer: LayerBlock,
    pub layer_blocks: Vec<LayerBlock>,
    /// Fraction of the window each layer was occupied (index 0: layer 1).
    pub occupancy: Vec<f64>,
    pub steps: u64,
}

/// Run a scene with the layer observer.
pub fn run_one(scene: &Scene) -> Result<RunResult> {
    let mut layers = OnFirst::new(Layers::new, false);
    let done = crate::run::simulate(scene, &mut [&mut layers], |_, _| {})?;
    let l = layers.inner.expect("observed");
    Ok(RunResult {
        v: done.drift.result(),
        layers: l.number_of_layers(),
        by_layer: l.cumulative(),
        layer_blocks: l.blocks.clone(),
        occupancy: l.occupancy(),
        steps: done.world.step,
    })
}

/// Seeded copies of a scene: seed k of point p gets `scene.run.seed + 1000 p + k`.
pub fn seeded(scene: &Scene, point: usize, k: usize) -> Scene {
    let mut s = scene.clone();
    s.run.seed = scene.run.seed + 1000 * point as u64 + k as u64;
    s
}

/// ⟨v_L⟩ per layer of species `sp` over all blocks of all runs: (layer, mean, standard error
/// over the blocks in which the species visited the layer, number of such blocks), and the
/// mean ⟨m_L⟩ per layer.
pub fn by_layer(runs: &[RunResult], sp: usize) -> Vec<(usize, f64, f64, usize, f64)> {
    let nl = runs.iter().flat_map(|r| r.layer_blocks.iter()).map(|b| b.v.get(sp).map_or(0, Vec::len)).max().unwrap_or(0);
    (0..nl)
        .map(|l| {
            let vs: Vec<f64> = runs
                .iter()
                .flat_map(|r| r.layer_blocks.iter())
                .filter(|b| b.samples.get(sp).and_then(|s| s.get(l)).copied().unwrap_or(0) > 0)
                .map(|b| b.v[sp][l])
                .collect();
            let ms: Vec<f64> =
                runs.iter().flat_map(|r| r.layer_blocks.iter()).map(|b| b.m.get(sp).and_then(|m| m.get(l)).copied().unwrap_or(0.0)).collect();
            let (m, se) = crate::observe::mean_se(&vs);
            let mass = if ms.is_empty() { 0.0 } else { ms.iter().sum::<f64>() / ms.len() as f64 };
            (l + 1, m, se, vs.len(), mass)
        })
        .collect()
}

/// Results of one point: per species (mean over seeds, combined standard error) and L.
#[derive(Clone, Debug)]
pub struct Point {
    pub value: f64,
    pub v: Vec<(f64, f64)>,
    pub layers: f64,
    pub runs: Vec<RunResult>,
}

/// Combine runs: mean of the runs' ⟨v⟩, standard error √(Σ SE_k²)/K.
pub fn combine(runs: &[RunResult]) -> (Vec<(f64, f64)>, f64) {
    let k = runs.len() as f64;
    let ns = runs[0].v.len();
    let v = (0..ns)
        .map(|s| {
            let m = runs.iter().map(|r| r.v[s].0).sum::<f64>() / k;
            let se = runs.iter().map(|r| r.v[s].1.powi(2)).sum::<f64>().sqrt() / k;
            (m, se)
        })
        .collect();
    (v, runs.iter().map(|r| r.layers).sum::<f64>() / k)
}

/// Run every (point, seed) in parallel; points in order. `done` is called after each run
/// (from any thread), for progress.
pub fn sweep(scenes: &[(f64, Scene)], seeds: usize, done: &(dyn Fn() + Sync)) -> Result<Vec<Point>> {
    let jobs: Vec<(usize, usize)> = (0..scenes.len()).flat_map(|p| (0..seeds).map(move |k| (p, k))).collect();
    let results: Vec<RunResult> = longest_first(
        &jobs,
        |&(p, _)| cost(&scenes[p].1),
        |&(p, k)| {
            let r = run_one(&seeded(&scenes[p].1, p, k));
            done();
            r
        },
    )?;
    Ok(scenes
        .iter()
        .enumerate()
        .map(|(p, (value, _))| {
            let runs = results[p * seeds..(p + 1) * seeds].to_vec();
            let (v, layers) = combine(&runs);
            Point { value: *value, v, layers, runs }
        })
        .collect())
}

/// A rough cost of a run of `scene`, for the order in which parallel jobs start: sub-grains
/// × steps, 5% more when the grains rotate. (The rotation work was once a quarter of a
/// dimer step; since the core's own sine and the fixed-length placement loops, the Table I
/// rows cost 18.6–21.6 ns per sub-grain-step against 19.7 for the monomers: `ratchet bench
/// --scenes <the eight rows> --wide '' --interleave`, docs/PERFORMANCE.md, item 5.)
pub fn cost(scene: &Scene) -> f64 {
    let rotating = scene.species.iter().any(|s| s.n > 1 && s.count > 0);
    scene.sub_grains() as f64 * scene.steps() as f64 * if rotating { 1.05 } else { 1.0 }
}

/// `f` of every job on rayon's pool, the results in job order. The jobs start in order of
/// decreasing `cost` (each worker takes the next when it is free: the longest-first rule),
/// so that the last to finish is a short one: started in job order, two threads split eight
/// Table I rows in halves and the second idled 3–6% of the run at the end, and a sweep over
/// pile sizes (figure 2: 1 to 600 sub-grains) far more. Which thread runs a job, and when,
/// does not change its result. On an error, no more jobs start, and the error of the first
/// failed job in job order is returned.
pub fn longest_first<J: Sync, R: Send>(
    jobs: &[J],
    cost: impl Fn(&J) -> f64,
    f: impl Fn(&J) -> Result<R> + Sync,
) -> Result<Vec<R>> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    // Stable, so equal costs keep their job order.
    order.sort_by(|&a, &b| cost(&jobs[b]).total_cmp(&cost(&jobs[a])));
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let slots: Vec<Mutex<Option<Result<R>>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    let workers = rayon::current_num_threads().min(jobs.len());
    (0..workers).into_par_iter().for_each(|_| {
        while !failed.load(Ordering::Relaxed) {
            let Some(&j) = order.get(next.fetch_add(1, Ordering::Relaxed)) else { break };
            let r = f(&jobs[j]);
            if r.is_err() {
                failed.store(true, Ordering::Relaxed);
            }
            *slots[j].lock().expect("a job panicked") = Some(r);
        }
    });
    let mut out = Vec::with_capacity(jobs.len());
    let mut first_err = None;
    for slot in slots {
        match slot.into_inner().expect("a job panicked") {
            Some(Ok(r)) => out.push(r),
            Some(Err(e)) => {
                first_err.get_or_insert(e);
            }
            None => {}
        }
    }
    match first_err {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_first_returns_results_in_job_order_and_the_first_error() {
        let jobs: Vec<u64> = (0..40).collect();
        // Costs that reverse and scramble the start order.
        let r = longest_first(&jobs, |&j| ((j * 7919) % 40) as f64, |&j| Ok(j * j)).unwrap();
        assert_eq!(r, jobs.iter().map(|j| j * j).collect::<Vec<_>>());
        // On one thread the jobs run in cost order 39, 38, …: job 9 fails, and no job after
        // it starts (3 would fail too).
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let ran = std::sync::atomic::AtomicUsize::new(0);
        let bad = |j: u64| Error::Input { field: "job".into(), value: j.to_string(), allowed: "not 3 or 9".into() };
        let e = pool.install(|| {
            longest_first(&jobs, |&j| j as f64, |&j| {
                ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if j == 3 || j == 9 { Err(bad(j)) } else { Ok(j) }
            })
        });
        assert_eq!(e.unwrap_err().to_string(), bad(9).to_string());
        assert_eq!(ran.into_inner(), 31);
        // Two failures that both run (the two costliest, one per thread, each waiting for the
        // other to start): the first in job order is returned, not the first to start.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let both = std::sync::Barrier::new(2);
        let e = pool.install(|| {
            longest_first(&jobs, |&j| if j == 5 { 2.0 } else if j == 0 { 1.0 } else { 0.0 }, |&j| {
                if j == 5 || j == 0 {
                    both.wait();
                    return Err(bad(j));
                }
                Ok(j)
            })
        });
        assert_eq!(e.unwrap_err().to_string(), bad(0).to_string());
    }

    #[test]
    fn parameters_by_alias_and_path() {
        let s = crate::scene::preset("table1-5-mono-di").unwrap();
        assert_eq!(set_param(&s, "amplitude", 1.25).unwrap().drive.amplitude, 1.25);
        let f = set_param(&s, "omega", 1.5).unwrap();
        assert_eq!((f.drive.omega, f.drive.frequency_hz), (Some(1.5), None));
        let f = set_param(&f, "frequency_hz", 40.0).unwrap();
        assert_eq!((f.drive.omega, f.drive.frequency_hz), (None, Some(40.0)));
        assert_eq!(set_param(&s, "species.1.count", 20.0).unwrap().species[1].count, 20);
        assert_eq!(set_param(&s, "model.k", 40.0).unwrap().model.k, 40.0);
        let l = set_param(&s, "lambda", 5.0).unwrap();
        assert_eq!((l.container.width, l.base.teeth), (5.0, 4));
        assert!(set_param(&s, "count", 2.5).unwrap_err().to_string().contains("integer"));
        assert!(set_param(&s, "drive.amplitud", 1.0).is_err());
        assert!(set_param(&s, "amplitude", -1.0).unwrap_err().to_string().contains("drive.amplitude"));
    }

    #[test]
    fn assignments() {
        let s = crate::scene::preset("table1-2-dimers").unwrap();
        let (p, v) = parse_assignment("model.wall_model=mirror").unwrap();
        assert_eq!(set_value(&s, &p, v, "--set").unwrap().model.wall_model, crate::model::WallModel::Mirror);
        let (p, v) = parse_assignment("model.rotation_drag = false").unwrap();
        assert!(!set_value(&s, &p, v, "--set").unwrap().model.rotation_drag);
        let (p, v) = parse_assignment("base.teeth=8").unwrap();
        assert_eq!(set_value(&s, &p, v, "--set").unwrap().base.teeth, 8);
        let (p, v) = parse_assignment("model.wall_model=sideways").unwrap();
        let e = set_value(&s, &p, v, "--set").unwrap_err().to_string();
        assert!(e.contains("--set model.wall_model") && e.contains("closest"), "{e}");
        assert!(parse_assignment("nothing").is_err());
    }

    #[test]
    fn ranges() {
        assert_eq!(parse_range("0.5:1.5:0.25").unwrap(), vec![0.5, 0.75, 1.0, 1.25, 1.5]);
        assert_eq!(parse_range("3").unwrap(), vec![3.0]);
        assert!(parse_range("1:0:0.1").is_err());
        assert!(parse_range("0:1:0").is_err());
        assert!(parse_range("a:1:1").is_err());
    }
}
