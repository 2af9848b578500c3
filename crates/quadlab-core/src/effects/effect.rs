//! What an effect declares: the [`Effect`] trait, which every file of this
//! folder implements, and the small types it speaks in.
//!
//! One effect is one file: its contract name and keys (with units, ranges
//! and help), where it acts, its law (a force, a moment or a factor on
//! thrust, generic over [`Real`] so one vehicle and a SIMD batch run the
//! same code), its kinks, its diagnosis candidate and its cause sentence.
//! Nothing has a default that could hide a forgotten part: a new effect that
//! leaves out its help, its candidate or its sentence does not compile. The
//! law's hooks ([`Effect::force`], [`Effect::torque`], [`Effect::factors`])
//! default to "no term", since most effects have only one of them.

use crate::error::Result;
use crate::json::Obj;
use crate::lanes::{Real, M3, V3};
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// The numbers an effect's law reads, precomputed once per model (per
/// unit mass where that saves a division in the step). Four are enough for
/// every effect; unused ones are zero.
pub type Pack<T> = [T; 4];

/// Where an effect acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Applies {
    /// In free flight only (on a rig it is ignored).
    Free,
    /// On a bench rig only.
    Rig,
    /// Everywhere.
    Both,
}

impl Applies {
    /// Whether the effect acts on `rig`.
    pub fn on(self, rig: Rig) -> bool {
        match self {
            Applies::Free => rig == Rig::Free,
            Applies::Rig => rig != Rig::Free,
            Applies::Both => true,
        }
    }
}

/// The form of a key's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One number.
    Scalar,
    /// [x, y].
    Vec2,
    /// [x, y, z].
    Vec3,
    /// A rotor number 1..4.
    Rotor,
}

impl Shape {
    /// How many numbers of the flat parameter vector the key takes.
    pub const fn count(self) -> usize {
        match self {
            Shape::Scalar | Shape::Rotor => 1,
            Shape::Vec2 => 2,
            Shape::Vec3 => 3,
        }
    }
}

/// One parameter key of an effect (FORMATS §4): what the page's slider,
/// the validation and the docs read.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    /// The contract's key.
    pub name: &'static str,
    /// The symbol shown beside a slider.
    pub symbol: &'static str,
    /// SI unit ("" for a pure number).
    pub unit: &'static str,
    pub shape: Shape,
    /// A slider's range (not the validation's: see `valid`).
    pub slider: (f64, f64),
    /// Whether the slider is logarithmic.
    pub log: bool,
    /// The values a file may hold.
    pub valid: Valid,
    /// What the number is, in a sentence.
    pub help: &'static str,
}

/// The values a key accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Valid {
    /// Any finite number.
    Finite,
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite and > 0.
    Positive,
    /// Finite and > this.
    Above(f64),
}

impl Valid {
    /// Whether `x` is accepted.
    pub fn accepts(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Valid::Finite => true,
                Valid::NonNegative => x >= 0.0,
                Valid::Positive => x > 0.0,
                Valid::Above(a) => x > a,
            }
    }

    /// What is wanted, for messages.
    pub fn what(self) -> String {
        match self {
            Valid::Finite => "finite".into(),
            Valid::NonNegative => "finite and >= 0".into(),
            Valid::Positive => "finite and > 0".into(),
            Valid::Above(a) => format!("finite and > {a}"),
        }
    }
}

impl Key {
    /// Read this scalar key from `o`, validated.
    pub fn read_f64(&self, o: &Obj) -> Result<f64> {
        let v = self.valid;
        o.f64_where(self.name, &v.what(), |x| v.accepts(x))
    }

    /// Read this [x, y, z] key from `o`, validated.
    pub fn read_vec3(&self, o: &Obj) -> Result<[f64; 3]> {
        let v = self.valid;
        o.vec3_where(self.name, &v.what(), |x| v.accepts(x))
    }
}

/// The numbers of a vehicle that the effects size themselves by: typical
/// values, and the bounds of a plausible fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    pub mass: f64,
    pub g: f64,
    pub arm: f64,
    pub k: f64,
    pub b: f64,
    pub inertia: [f64; 3],
    /// The rotor speed of a level hover, sqrt(m·g/(4k)) (rad/s).
    pub hover_w: f64,
}

impl Vehicle {
    /// The weight m·g (N): the hover thrust.
    pub fn weight(&self) -> f64 {
        self.mass * self.g
    }
    /// The mean of the three moments of inertia.
    pub fn inertia_mean(&self) -> f64 {
        (self.inertia[0] + self.inertia[1] + self.inertia[2]) / 3.0
    }
}

/// What a log lets a diagnosis see, for deciding which effects it can
/// reveal.
#[derive(Clone, Debug, PartialEq)]
pub struct Sight {
    pub rig: Rig,
    /// Seconds from the first sample to the last.
    pub duration: f64,
    /// Whether a position or velocity is measured (and the rig translates).
    pub moves: bool,
    /// Whether an angle or a body rate is measured.
    pub turns: bool,
    /// Whether any rotor runs.
    pub rotors_on: bool,
    /// Whether the logged commands (rotor speeds or external moments)
    /// change.
    pub commands_vary: bool,
    /// The lowest measured height (m), if z is measured.
    pub z_min: Option<f64>,
    /// The body axes the rig lets turn (0 = x, 1 = y, 2 = z).
    pub free_axes: Vec<usize>,
    /// Whether the rotor speeds are measured (`wm1..wm4`): then they, not a
    /// model of the motors, drive the rotors.
    pub measured_rotors: bool,
    /// The median sample interval (s).
    pub dt: f64,
    /// The largest relative fall of the measured battery voltage over the
    /// log that its data allow (first tenth against last, plus three
    /// standard errors, extended to the whole log), where `vbat` is logged.
    pub vbat_drop: Option<f64>,
}

#[cfg(test)]
impl Sight {
    /// A 20 s log at 200 Hz on `rig` whose commands vary and which measures
    /// every channel the rig moves (for the effects' tests).
    pub fn example(rig: Rig) -> Sight {
        Sight {
            rig,
            duration: 20.0,
            moves: rig.translates(),
            turns: true,
            rotors_on: true,
            commands_vary: true,
            z_min: None,
            free_axes: (0..3).filter(|&a| rig.free_rates()[a]).collect(),
            measured_rotors: false,
            dt: 0.005,
            vbat_drop: None,
        }
    }
}

/// How a diagnosis fits an effect: which components of its flat parameter
/// vector ([`Effect::to_vec`]) are free, with scales, bounds and starts.
/// The bounds are those of a plausible value for the vehicle: a fit that
/// ends at one is reported `at_bound` and never named the cause.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Spec {
    /// A qualifier of the label (e.g. "rotor 3"), when one effect gives
    /// several candidates.
    pub qualifier: Option<String>,
    /// The full parameter vector, with the fixed components set.
    pub template: Vec<f64>,
    /// Indices of the fitted components.
    pub free: Vec<usize>,
    pub scale: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Starting points of the free components.
    pub starts: Vec<Vec<f64>>,
    /// A component that follows another: (i, j, c) sets component j to
    /// c times component i (after the free ones are set), for a direction
    /// known from elsewhere whose size the fit finds.
    pub tie: Option<(usize, usize, f64)>,
    /// The size of change the log cannot tell from the vehicle's own
    /// scatter (where one is known): a fit whose free components all stay
    /// within ±spread is reported `within_spread` and never named the cause.
    pub spread: Option<f64>,
}

impl Spec {
    /// Every component of a `len`-vector free, with the same scale, bounds
    /// and start.
    pub fn uniform(len: usize, scale: f64, lower: f64, upper: f64, start: f64) -> Spec {
        Spec::axes(
            len,
            &(0..len).collect::<Vec<_>>(),
            scale,
            lower,
            upper,
            start,
        )
    }

    /// The components `free` of a `len`-vector free (the others 0).
    pub fn axes(
        len: usize,
        free: &[usize],
        scale: f64,
        lower: f64,
        upper: f64,
        start: f64,
    ) -> Spec {
        let k = free.len();
        Spec {
            qualifier: None,
            template: vec![0.0; len],
            free: free.to_vec(),
            scale: vec![scale; k],
            lower: vec![lower; k],
            upper: vec![upper; k],
            starts: vec![vec![start; k]],
            tie: None,
            spread: None,
        }
    }

    /// The same search with component `j` held at its template value.
    pub fn fixing(mut self, j: usize) -> Spec {
        if let Some(k) = self.free.iter().position(|&i| i == j) {
            self.free.remove(k);
            self.scale.remove(k);
            self.lower.remove(k);
            self.upper.remove(k);
            for s in &mut self.starts {
                s.remove(k);
            }
        }
        self
    }

    /// One scalar with several starts (a law non-linear in it).
    pub fn scalar(scale: f64, lower: f64, upper: f64, starts: &[f64]) -> Spec {
        Spec {
            qualifier: None,
            template: vec![0.0],
            free: vec![0],
            scale: vec![scale],
            lower: vec![lower],
            upper: vec![upper],
            starts: starts.iter().map(|&s| vec![s]).collect(),
            tie: None,
            spread: None,
        }
    }
}

/// What a diagnosis can do with an effect on a log: the candidates to fit,
/// or why the log cannot reveal it.
pub type Search = std::result::Result<Vec<Spec>, String>;

/// The state an effect's law sees at one stage of the derivative.
pub struct Ctx<'a, T> {
    /// Time since the start (s).
    pub t: T,
    /// Height of the centre of mass (m).
    pub z: T,
    /// Inertial velocity (m/s).
    pub v: V3<T>,
    /// Body rates (rad/s).
    pub nu: V3<T>,
    /// The body-to-inertial rotation, when an effect of the model needs it
    /// ([`Effect::NEEDS_ROTATION`]).
    pub r: Option<&'a M3<T>>,
    /// Actual rotor speeds (rad/s).
    pub w: &'a [T; 4],
    /// Rotor positions (x_i, y_i) in the body frame (m).
    pub rotor_xy: &'a [[T; 2]; 4],
    /// Total thrust along +z_b, with its factors (N).
    pub thrust: T,
    /// Σ s_i·ω_i (rad/s).
    pub omega_sum: T,
    pub mass: T,
    pub g: T,
}

/// Factors on the rotor terms: on thrust (and the roll and pitch moments it
/// makes), and on the yaw moment.
#[derive(Clone, Copy, Debug)]
pub struct Factors<T> {
    pub thrust: T,
    pub yaw: T,
}

/// Where a law has a kink (RK4 steps are cut there).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinks {
    /// A height (m).
    pub z: Option<f64>,
    /// A time since the start (s).
    pub t: Option<f64>,
}

/// An effect of FORMATS §4.
pub trait Effect: Sized + Clone + PartialEq + std::fmt::Debug {
    /// The contract's name.
    const NAME: &'static str;
    /// The contract's keys, in the order of [`Effect::to_vec`].
    const KEYS: &'static [Key];
    /// Where it acts.
    const APPLIES: Applies;
    /// What it is and its equation (the page's tooltip).
    const SUMMARY: &'static str;
    /// The diagnosis' sentence when the effect is the cause (before
    /// "fitted ...").
    const CAUSE: &'static str;
    /// Whether the law needs the whole rotation matrix (the thrust needs
    /// only its third column).
    const NEEDS_ROTATION: bool = false;

    /// Read from the effect's JSON object (its keys already checked).
    fn read(o: &Obj) -> Result<Self>;
    /// The JSON object under the contract's keys.
    fn write(&self) -> Map<String, Value>;
    /// The parameters as a flat vector, in [`Effect::KEYS`] order (then any
    /// the parameters file holds outside the effect: `motor_imbalance`'s
    /// second rotor).
    fn to_vec(&self) -> Vec<f64>;
    /// The inverse of [`Effect::to_vec`].
    fn from_vec(v: &[f64]) -> Self;
    /// What a check against the vehicle finds wrong (a key and why), beyond
    /// each key's own range.
    fn check(&self, v: &Vehicle) -> Option<(&'static str, String)>;

    /// A typical value for this vehicle (what the page switches it on with).
    fn typical(v: &Vehicle) -> Self;
    /// How a diagnosis fits it on a log, or why the log cannot show it.
    fn search(v: &Vehicle, s: &Sight) -> Search;

    /// The law's numbers for a vehicle (None: no term in the derivative,
    /// e.g. on a rig where the effect does not act).
    fn pack(&self, v: &Vehicle, rig: Rig) -> Option<Pack<f64>>;
    /// Where its law has kinks.
    fn kinks(_c: &Pack<f64>) -> Kinks {
        Kinks::default()
    }
    /// Multiply the rotor terms' factors at time `t` (s since the start)
    /// and height `z` (m).
    #[inline(always)]
    fn factors<T: Real>(_c: &Pack<T>, _t: T, _z: T, _f: &mut Factors<T>) {}
    /// Add its force per unit mass (inertial, m/s²) to `a`.
    #[inline(always)]
    fn force<T: Real>(_c: &Pack<T>, _x: &Ctx<T>, _a: &mut V3<T>) {}
    /// Add its moment (body, N·m) to `tau`.
    #[inline(always)]
    fn torque<T: Real>(_c: &Pack<T>, _x: &Ctx<T>, _tau: &mut V3<T>) {}
}

/// Why a log cannot reveal a force on the vehicle's centre of mass, if it
/// cannot.
pub fn translational(s: &Sight) -> std::result::Result<(), String> {
    if s.rig != Rig::Free {
        Err(format!("rig {} does not translate", s.rig.name()))
    } else if !s.moves {
        Err("the log measures no position or velocity".into())
    } else {
        Ok(())
    }
}

/// Why a bench effect cannot show in free flight.
pub fn on_rig(s: &Sight) -> std::result::Result<(), String> {
    if s.rig == Rig::Free {
        Err("acts on a bench rig only".into())
    } else {
        Ok(())
    }
}

/// A three-vector divided by the mass, packed (a force coefficient per
/// unit mass: the step then needs no division).
pub fn per_mass3(a: [f64; 3], mass: f64) -> Pack<f64> {
    [a[0] / mass, a[1] / mass, a[2] / mass, 0.0]
}
