//! The vehicle TOML format (units in every key) and its validation. See `data/vehicles/` for
//! complete examples and `data/vehicles/README.md` for every key.

use super::{
    AuxComponent, Auxiliary, Mass, MassAccounting, MassChoice, Part, RoadLoadParams, Vehicle,
};
use crate::bounds::{self, Bound};
use crate::data::{self, Source};
use crate::error::LoadError;
use crate::powertrain::{
    motor_file::load_motor_from, Allocation, Axle, Battery, Layout, Powertrain,
};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The vehicle file as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// Short name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[mass]`.
    pub mass: MassFile,
    /// `[road_load]`.
    pub road_load: RoadLoadFile,
    /// `[wheels]`.
    pub wheels: WheelsFile,
    /// `[powertrain]`.
    pub powertrain: PowertrainFile,
    /// `[battery]`.
    pub battery: BatteryFile,
    /// `[[auxiliary]]`.
    #[serde(default)]
    pub auxiliary: Vec<AuxiliaryFile>,
    /// `[chassis]`: tyre adhesion, for `--limits enforce`.
    #[serde(default)]
    pub chassis: Option<super::ChassisFile>,
}

/// `[mass]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MassFile {
    /// Mass stated by the source, kg.
    pub stated_mass_kg: Option<f64>,
    /// `stated` or `computed`; default: stated when given, else computed.
    #[serde(rename = "use")]
    pub use_: Option<MassChoice>,
    /// Rotating-parts equivalent mass, kg. Default 0.
    #[serde(default)]
    pub rotating_equivalent_mass_kg: f64,
    /// Cargo and occupants, kg. Default 0.
    #[serde(default)]
    pub cargo_mass_kg: f64,
    /// `[mass.accounting]`.
    pub accounting: Option<AccountingFile>,
}

/// `[mass.accounting]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AccountingFile {
    /// What the base is.
    #[serde(default)]
    pub base_name: String,
    /// Base mass, kg.
    pub base_mass_kg: f64,
    /// Parts removed.
    #[serde(default)]
    pub removed: Vec<PartFile>,
    /// Parts added (auxiliary components are added from `[[auxiliary]]` automatically).
    #[serde(default)]
    pub added: Vec<PartFile>,
}

/// A part in the accounting.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PartFile {
    /// Name.
    pub name: String,
    /// Mass of one, kg.
    pub mass_kg: f64,
    /// How many; default 1.
    #[serde(default = "one")]
    pub count: u32,
}

fn one() -> u32 {
    1
}

/// `[road_load]`: either the four physical coefficients or the three coast-down ones.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoadLoadFile {
    /// m^2.
    pub frontal_area_m2: Option<f64>,
    /// C_D.
    pub drag_coefficient: Option<f64>,
    /// f_R.
    pub rolling_coefficient: Option<f64>,
    /// kg/m^3; default 1.2.
    pub air_density_kg_per_m3: Option<f64>,
    /// Coast-down A, N.
    pub coast_down_a_n: Option<f64>,
    /// Coast-down B, N/(m/s).
    pub coast_down_b_n_per_mps: Option<f64>,
    /// Coast-down C, N/(m/s)^2.
    pub coast_down_c_n_per_mps2: Option<f64>,
}

/// `[wheels]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WheelsFile {
    /// Tire rolling radius, m.
    pub rolling_radius_m: f64,
}

/// `[powertrain]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PowertrainFile {
    /// `central` or `in-wheel`.
    pub layout: String,
    /// Number of in-wheel motors (in-wheel only); default 2.
    pub motor_count: Option<u32>,
    /// Reduction ratio motor/wheel (central only).
    pub gear_ratio: Option<f64>,
    /// eta_t; default 1.
    #[serde(default = "one_f")]
    pub transmission_efficiency: f64,
    /// eta_i.
    pub inverter_efficiency: f64,
    /// Built-in motor name or path to a motor TOML (relative to this file).
    pub motor: String,
    /// eta_recover, share of braking power the motors take; default 1.
    #[serde(default = "one_f")]
    pub braking_recovery_fraction: f64,
    /// Regeneration stops below this speed, km/h; default 0.
    #[serde(default)]
    pub regen_min_speed_kmh: f64,
    /// Regenerated power limit at the battery, kW; default none.
    pub regen_max_power_kw: Option<f64>,
    /// Charge the motors' spin (no-load) losses; default true. `false` is the paper's model
    /// (a motor at zero torque costs nothing).
    #[serde(default = "true_b")]
    pub spin_losses: bool,
    /// A central motor with a disconnect clutch: no spin loss while it is disengaged (when
    /// it would not deliver or recover power); default false.
    #[serde(default)]
    pub disconnect_clutch: bool,
    /// `equal` (default), `fixed:SHARE` (front share) or `optimal`: the split of the wheel
    /// torque between two driven axles (with `[powertrain.rear]`).
    pub allocation: Option<String>,
    /// `[powertrain.rear]`: a second, rear driven axle.
    pub rear: Option<RearAxleFile>,
}

/// `[powertrain.rear]`: the rear driven axle (the `[powertrain]` keys are the front's).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RearAxleFile {
    /// `central` or `in-wheel`.
    pub layout: String,
    /// Number of in-wheel motors (in-wheel only); default 2.
    pub motor_count: Option<u32>,
    /// Reduction ratio motor/wheel (central only).
    pub gear_ratio: Option<f64>,
    /// eta_t of this axle; default 1.
    #[serde(default = "one_f")]
    pub transmission_efficiency: f64,
    /// Built-in motor name or path to a motor TOML (relative to the vehicle file).
    pub motor: String,
}

fn true_b() -> bool {
    true
}

fn one_f() -> f64 {
    1.0
}

/// `[battery]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BatteryFile {
    /// eta_d.
    pub discharge_efficiency: f64,
    /// eta_c.
    pub charge_efficiency: f64,
    /// Usable capacity, kWh.
    pub usable_capacity_kwh: Option<f64>,
    /// Initial state of charge, fraction; default 0.9.
    pub initial_soc: Option<f64>,
    /// Largest charge power accepted, kW.
    pub max_charge_power_kw: Option<f64>,
    /// Charger efficiency, wall to battery terminals; default 0.875.
    pub charger_efficiency: Option<f64>,
    /// Largest discharge power delivered, kW (enforced by `--limits enforce`).
    pub max_discharge_power_kw: Option<f64>,
}

/// `[[auxiliary]]`: totals, or a bill of materials in `[[auxiliary.components]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AuxiliaryFile {
    /// Name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Total power, W (when no components are given).
    pub power_w: Option<f64>,
    /// Total mass, kg (when no components are given).
    pub mass_kg: Option<f64>,
    /// Bill of materials.
    #[serde(default)]
    pub components: Vec<ComponentFile>,
}

/// A row of an auxiliary's bill of materials.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentFile {
    /// Component.
    pub name: String,
    /// Make and model.
    #[serde(default)]
    pub model: String,
    /// Power of one, W; default 0.
    #[serde(default)]
    pub power_w: f64,
    /// Mass of one, kg; default 0.
    #[serde(default)]
    pub mass_kg: f64,
    /// How many; default 1.
    #[serde(default = "one")]
    pub count: u32,
}

struct Check<'a> {
    src: &'a str,
}

impl Check<'_> {
    fn err(&self, field: &str, value: impl ToString, reason: &str) -> LoadError {
        LoadError::Invalid {
            source_name: self.src.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
    fn fraction(&self, field: &str, v: f64) -> Result<f64, LoadError> {
        self.bounded(field, v, &bounds::EFFICIENCY)
    }
    fn bounded(&self, field: &str, v: f64, b: &Bound) -> Result<f64, LoadError> {
        b.check(v).map_err(|reason| self.err(field, v, &reason))
    }
    fn part(&self, field: &str, p: &PartFile) -> Result<Part, LoadError> {
        Ok(Part {
            name: p.name.clone(),
            mass_kg: self.bounded(
                &format!("{field}.mass_kg"),
                p.mass_kg,
                &bounds::PART_MASS_KG,
            )?,
            count: p.count,
        })
    }
}

impl VehicleFile {
    /// Parse TOML text; `source_name` names it in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, LoadError> {
        toml::from_str(text).map_err(|e| LoadError::Toml {
            source_name: source_name.to_string(),
            message: crate::files::toml_message(text, &e),
        })
    }

    /// Validate and build. `source` resolves the motor name; `src` names the file in errors.
    pub fn build(&self, source: &Source, src: &str) -> Result<Vehicle, LoadError> {
        let c = Check { src };
        // Auxiliaries first: their masses enter the accounting.
        let mut auxiliaries = Vec::new();
        for (i, a) in self.auxiliary.iter().enumerate() {
            let f = format!("auxiliary[{i}]");
            let mut components = Vec::new();
            for (j, k) in a.components.iter().enumerate() {
                let g = format!("{f}.components[{j}]");
                components.push(AuxComponent {
                    name: k.name.clone(),
                    model: k.model.clone(),
                    power_w: c.bounded(&format!("{g}.power_w"), k.power_w, &bounds::AUX_POWER_W)?,
                    mass_kg: c.bounded(
                        &format!("{g}.mass_kg"),
                        k.mass_kg,
                        &bounds::PART_MASS_KG,
                    )?,
                    count: k.count,
                });
            }
            let (power_w, mass_kg) = if components.is_empty() {
                (
                    c.bounded(
                        &format!("{f}.power_w"),
                        a.power_w.unwrap_or(0.0),
                        &bounds::AUX_POWER_W,
                    )?,
                    c.bounded(
                        &format!("{f}.mass_kg"),
                        a.mass_kg.unwrap_or(0.0),
                        &bounds::PART_MASS_KG,
                    )?,
                )
            } else {
                if a.power_w.is_some() || a.mass_kg.is_some() {
                    return Err(c.err(
                        &f,
                        &a.name,
                        "give power_w/mass_kg or components, not both: totals are computed from the components",
                    ));
                }
                let n = |k: &AuxComponent| f64::from(k.count);
                (
                    components.iter().map(|k| k.power_w * n(k)).sum(),
                    components.iter().map(|k| k.mass_kg * n(k)).sum(),
                )
            };
            auxiliaries.push(Auxiliary {
                name: a.name.clone(),
                description: a.description.clone(),
                components,
                power_w,
                mass_kg,
            });
        }
        let aux_mass: f64 = auxiliaries.iter().map(|a| a.mass_kg).sum();
        let aux_power_w: f64 = auxiliaries.iter().map(|a| a.power_w).sum();
        c.bounded(
            "auxiliary (total power_w)",
            aux_power_w,
            &bounds::AUX_POWER_W,
        )?;
        c.bounded("auxiliary (total mass_kg)", aux_mass, &bounds::PART_MASS_KG)?;

        let m = &self.mass;
        let accounting = match &m.accounting {
            Some(a) => Some(MassAccounting {
                base_name: a.base_name.clone(),
                base_mass_kg: c.bounded(
                    "mass.accounting.base_mass_kg",
                    a.base_mass_kg,
                    &bounds::VEHICLE_MASS_KG,
                )?,
                removed: a
                    .removed
                    .iter()
                    .enumerate()
                    .map(|(i, p)| c.part(&format!("mass.accounting.removed[{i}]"), p))
                    .collect::<Result<_, _>>()?,
                added: a
                    .added
                    .iter()
                    .enumerate()
                    .map(|(i, p)| c.part(&format!("mass.accounting.added[{i}]"), p))
                    .collect::<Result<_, _>>()?,
            }),
            None => None,
        };
        let computed_mass_kg = accounting.as_ref().map(|a| {
            a.base_mass_kg - a.removed.iter().map(Part::total_mass_kg).sum::<f64>()
                + a.added.iter().map(Part::total_mass_kg).sum::<f64>()
                + aux_mass
        });
        let stated_mass_kg = match m.stated_mass_kg {
            Some(v) => Some(c.bounded("mass.stated_mass_kg", v, &bounds::VEHICLE_MASS_KG)?),
            None => None,
        };
        let choice = m.use_.unwrap_or(if stated_mass_kg.is_some() {
            MassChoice::Stated
        } else {
            MassChoice::Computed
        });
        let vehicle_mass_kg = match choice {
            MassChoice::Stated => stated_mass_kg
                .ok_or_else(|| c.err("mass.use", "stated", "no mass.stated_mass_kg given"))?,
            MassChoice::Computed => computed_mass_kg
                .ok_or_else(|| c.err("mass.use", "computed", "no [mass.accounting] given"))?,
        };
        let vehicle_mass_kg =
            c.bounded("mass (as used)", vehicle_mass_kg, &bounds::VEHICLE_MASS_KG)?;
        let mass = Mass {
            vehicle_mass_kg,
            stated_mass_kg,
            computed_mass_kg,
            choice,
            accounting,
            rotating_equivalent_mass_kg: c.bounded(
                "mass.rotating_equivalent_mass_kg",
                m.rotating_equivalent_mass_kg,
                &bounds::PART_MASS_KG,
            )?,
            cargo_mass_kg: c.bounded(
                "mass.cargo_mass_kg",
                m.cargo_mass_kg,
                &bounds::PART_MASS_KG,
            )?,
        };

        let r = &self.road_load;
        let physical = [r.frontal_area_m2, r.drag_coefficient, r.rolling_coefficient];
        let coast = [
            r.coast_down_a_n,
            r.coast_down_b_n_per_mps,
            r.coast_down_c_n_per_mps2,
        ];
        let road_load = match (
            physical.iter().all(Option::is_some),
            coast.iter().all(Option::is_some),
        ) {
            (true, false) if coast.iter().all(Option::is_none) => RoadLoadParams::Physical {
                frontal_area_m2: c.bounded(
                    "road_load.frontal_area_m2",
                    physical[0].unwrap_or(0.0),
                    &bounds::FRONTAL_AREA_M2,
                )?,
                drag_coefficient: c.bounded(
                    "road_load.drag_coefficient",
                    physical[1].unwrap_or(0.0),
                    &bounds::DRAG_COEFFICIENT,
                )?,
                rolling_coefficient: c.bounded(
                    "road_load.rolling_coefficient",
                    physical[2].unwrap_or(0.0),
                    &bounds::ROLLING_COEFFICIENT,
                )?,
                air_density_kg_per_m3: c.bounded(
                    "road_load.air_density_kg_per_m3",
                    r.air_density_kg_per_m3.unwrap_or(1.2),
                    &bounds::AIR_DENSITY_KG_PER_M3,
                )?,
            },
            (false, true) if physical.iter().all(Option::is_none) => RoadLoadParams::CoastDown {
                a_n: c.bounded(
                    "road_load.coast_down_a_n",
                    coast[0].unwrap_or(0.0),
                    &bounds::COAST_DOWN_A_N,
                )?,
                b_n_per_mps: c.bounded(
                    "road_load.coast_down_b_n_per_mps",
                    coast[1].unwrap_or(0.0),
                    &bounds::COAST_DOWN_B_N_PER_MPS,
                )?,
                c_n_per_mps2: c.bounded(
                    "road_load.coast_down_c_n_per_mps2",
                    coast[2].unwrap_or(0.0),
                    &bounds::COAST_DOWN_C_N_PER_MPS2,
                )?,
            },
            _ => {
                return Err(c.err(
                    "road_load",
                    "",
                    "give either frontal_area_m2, drag_coefficient and rolling_coefficient \
                     (air_density_kg_per_m3 optional), or coast_down_a_n, coast_down_b_n_per_mps \
                     and coast_down_c_n_per_mps2",
                ))
            }
        };

        let p = &self.powertrain;
        let layout = parse_layout(&c, "powertrain", &p.layout, p.motor_count, p.gear_ratio)?;
        let recovery = p.braking_recovery_fraction;
        if !(recovery.is_finite() && (0.0..=1.0).contains(&recovery)) {
            return Err(c.err(
                "powertrain.braking_recovery_fraction",
                recovery,
                "must be a fraction in [0, 1]",
            ));
        }
        if p.disconnect_clutch && !matches!(layout, Layout::Central { .. }) {
            return Err(c.err(
                "powertrain.disconnect_clutch",
                true,
                "only a central motor can be disconnected (in-wheel motors turn with their wheels)",
            ));
        }
        let motor = Arc::new(load_motor_from(&p.motor, source)?);
        let rear = match &p.rear {
            Some(r) => Some(Axle {
                layout: parse_layout(
                    &c,
                    "powertrain.rear",
                    &r.layout,
                    r.motor_count,
                    r.gear_ratio,
                )?,
                transmission_efficiency: c.fraction(
                    "powertrain.rear.transmission_efficiency",
                    r.transmission_efficiency,
                )?,
                // The same motor named on both axles is loaded once and shared, so the
                // axles share their prepared columns in the kernels.
                motor: if r.motor == p.motor {
                    Arc::clone(&motor)
                } else {
                    Arc::new(load_motor_from(&r.motor, source)?)
                },
            }),
            None => None,
        };
        let allocation: Allocation = match &p.allocation {
            Some(a) => a
                .parse()
                .map_err(|e: String| c.err("powertrain.allocation", a, &e))?,
            None => Allocation::Equal,
        };
        if rear.is_none() && p.allocation.is_some() {
            return Err(c.err(
                "powertrain.allocation",
                allocation,
                "needs a second driven axle ([powertrain.rear])",
            ));
        }
        let powertrain = Powertrain {
            rear,
            allocation,
            spin_losses: p.spin_losses,
            disconnect_clutch: p.disconnect_clutch,
            layout,
            transmission_efficiency: c.fraction(
                "powertrain.transmission_efficiency",
                p.transmission_efficiency,
            )?,
            inverter_efficiency: c
                .fraction("powertrain.inverter_efficiency", p.inverter_efficiency)?,
            motor,
            braking_recovery_fraction: recovery,
            regen_min_speed_mps: c.bounded(
                "powertrain.regen_min_speed_kmh",
                p.regen_min_speed_kmh,
                &bounds::REGEN_MIN_SPEED_KMH,
            )? / 3.6,
            regen_max_power_w: match p.regen_max_power_kw {
                Some(v) => Some(
                    c.bounded("powertrain.regen_max_power_kw", v, &bounds::POWER_LIMIT_KW)?
                        * 1000.0,
                ),
                None => None,
            },
        };

        let b = &self.battery;
        let initial_soc = b.initial_soc.unwrap_or(0.9);
        if !(initial_soc.is_finite() && (0.0..=1.0).contains(&initial_soc)) {
            return Err(c.err(
                "battery.initial_soc",
                initial_soc,
                "must be a fraction in [0, 1]",
            ));
        }
        let battery = Battery {
            discharge_efficiency: c
                .fraction("battery.discharge_efficiency", b.discharge_efficiency)?,
            charge_efficiency: c.fraction("battery.charge_efficiency", b.charge_efficiency)?,
            usable_capacity_wh: match b.usable_capacity_kwh {
                Some(v) => Some(
                    c.bounded(
                        "battery.usable_capacity_kwh",
                        v,
                        &bounds::BATTERY_CAPACITY_KWH,
                    )? * 1000.0,
                ),
                None => None,
            },
            initial_soc,
            max_charge_power_w: match b.max_charge_power_kw {
                Some(v) => Some(
                    c.bounded("battery.max_charge_power_kw", v, &bounds::POWER_LIMIT_KW)? * 1000.0,
                ),
                None => None,
            },
            charger_efficiency: match b.charger_efficiency {
                Some(v) => c.fraction("battery.charger_efficiency", v)?,
                None => crate::powertrain::DEFAULT_CHARGER_EFFICIENCY,
            },
            max_discharge_power_w: match b.max_discharge_power_kw {
                Some(v) => Some(
                    c.bounded("battery.max_discharge_power_kw", v, &bounds::POWER_LIMIT_KW)?
                        * 1000.0,
                ),
                None => None,
            },
        };

        Ok(Vehicle {
            name: self.name.clone(),
            description: self.description.clone(),
            mass,
            road_load,
            wheel_radius_m: c.bounded(
                "wheels.rolling_radius_m",
                self.wheels.rolling_radius_m,
                &bounds::WHEEL_RADIUS_M,
            )?,
            powertrain,
            battery,
            auxiliaries,
            chassis: self.chassis.as_ref().map(|f| f.build(src)).transpose()?,
        })
    }
}

fn parse_layout(
    c: &Check<'_>,
    table: &str,
    layout: &str,
    motor_count: Option<u32>,
    gear_ratio: Option<f64>,
) -> Result<Layout, LoadError> {
    let layout = match layout {
        "central" => {
            if motor_count.is_some_and(|n| n != 1) {
                return Err(c.err(
                    &format!("{table}.motor_count"),
                    motor_count.unwrap_or(0),
                    "a central layout has one motor",
                ));
            }
            Layout::Central {
                gear_ratio: c.bounded(
                    &format!("{table}.gear_ratio"),
                    gear_ratio.ok_or_else(|| {
                        c.err(
                            &format!("{table}.gear_ratio"),
                            "missing",
                            "required for a central motor",
                        )
                    })?,
                    &bounds::GEAR_RATIO,
                )?,
            }
        }
        "in-wheel" => {
            if gear_ratio.is_some_and(|g| (g - 1.0).abs() > 0.0) {
                return Err(c.err(
                    &format!("{table}.gear_ratio"),
                    gear_ratio.unwrap_or(0.0),
                    "in-wheel motors are direct drive; omit it",
                ));
            }
            let count = motor_count.unwrap_or(2);
            if count == 0 {
                return Err(c.err(&format!("{table}.motor_count"), 0, "must be at least 1"));
            }
            Layout::InWheel { count }
        }
        other => {
            return Err(c.err(
                &format!("{table}.layout"),
                other,
                "must be `central` or `in-wheel`",
            ))
        }
    };
    Ok(layout)
}

/// Names of the built-in vehicles.
pub fn builtin_vehicles() -> Vec<&'static str> {
    data::builtin_names("vehicles/")
}

/// Load a vehicle: a built-in name (see [`builtin_vehicles`]) or a path to a vehicle TOML.
///
/// ```
/// let v = evenergy::vehicle::load_vehicle("iwm-aev").unwrap();
/// assert!((v.aux_power_w() - 240.0).abs() < 0.1);
/// ```
pub fn load_vehicle(name_or_path: &str) -> Result<Vehicle, LoadError> {
    let (text, src, source) = data::resolve("vehicle", "vehicles/", name_or_path, &Source::Cwd)?;
    VehicleFile::from_toml_str(&text, &src)?.build(&source, &src)
}
