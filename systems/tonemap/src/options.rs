//! The command-line options of the operators, one table for all of them.
//!
//! One flag per concept: operators that share a concept share its flag
//! (`--key`, `--white`, `--display-adaptation`, `--display-white`,
//! `--sigma-spatial`, `--sigma-range`, `--beta`, `--beta-rod`), and each
//! operator keeps its own default for it. [`OPTIONS`] lists every option
//! with the operators that read it, each reader with its default and how
//! the option's text sets its parameter. The same table gives the
//! validation ([`OperatorOptions::resolve`]: an option the operator does
//! not read is an error naming the operators that do), the `--help`
//! lines and headings, and the operator × option × default table
//! ([`defaults_table`]) that ends the long help and README's tone-mapping
//! section.
//!
//! With the `cli` feature, [`OperatorOptions`] is a `clap::Args` that
//! records which options were given on the command line (none has a clap
//! default, so an explicit value equal to the default is still "given").

use crate::curves::{AcesFit, HableConstants};
use crate::ledda::default_rod_beta;
use crate::params::{parse_positive, parse_unit};
use crate::registry::{OperatorParams, UnknownOperator, OPERATORS};
use crate::reinhard::{Key, White};

/// One operator reading an option.
pub struct Reader {
    /// The operator's name (one of [`OPERATORS`]).
    pub operator: &'static str,
    /// The operator's default, as it would be written on the command line
    /// (or in words where it is derived from another parameter).
    pub default: fn(&OperatorParams) -> String,
    /// Set the operator's parameter from the option's text; the error says
    /// what the text should be.
    pub set: fn(&mut OperatorParams, &str) -> Result<(), String>,
}

/// One command-line option of the operators.
pub struct OperatorOption {
    /// The long flag, without `--`.
    pub flag: &'static str,
    /// The value's name in `--help`.
    pub value_name: &'static str,
    /// The `--help` line: what it is, its unit and range.
    pub help: &'static str,
    /// The `--help` heading: the operators that read it, in [`OPERATORS`]
    /// order (a test checks it against `readers`).
    pub heading: &'static str,
    /// The operators that read it, in [`OPERATORS`] order.
    pub readers: &'static [Reader],
}

impl OperatorOption {
    /// The reader for `operator`, if it reads this option.
    pub fn reader(&self, operator: &str) -> Option<&Reader> {
        self.readers.iter().find(|r| r.operator == operator)
    }

    /// The names of the operators that read it, comma-separated.
    pub fn reader_names(&self) -> String {
        let names: Vec<&str> = self.readers.iter().map(|r| r.operator).collect();
        names.join(", ")
    }
}

fn pos(s: &str) -> Result<f64, String> {
    parse_positive(s)
}

fn pos32(s: &str) -> Result<f32, String> {
    parse_positive(s).map(|v| v as f32)
}

fn unit(s: &str) -> Result<f64, String> {
    parse_unit(s)
}

fn finite32(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("'{s}' is not a finite number")),
    }
}

fn above_one32(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && v > 1.0 => Ok(v),
        _ => Err(format!("'{s}' is not a finite number > 1")),
    }
}

fn count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("'{s}' is not a whole number ≥ 1")),
    }
}

fn boolean(s: &str) -> Result<bool, String> {
    match s {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(format!("'{s}' is not true or false")),
    }
}

fn hable_constants(s: &str) -> Result<HableConstants, String> {
    match s {
        "blog" => Ok(HableConstants::Blog),
        "gdc" => Ok(HableConstants::Gdc),
        _ => Err(format!("'{s}' is not blog or gdc")),
    }
}

fn aces_fit(s: &str) -> Result<AcesFit, String> {
    match s {
        "hill" => Ok(AcesFit::Hill),
        "narkowicz" => Ok(AcesFit::Narkowicz),
        _ => Err(format!("'{s}' is not hill or narkowicz")),
    }
}

fn hable_constants_name(c: HableConstants) -> String {
    match c {
        HableConstants::Blog => "blog",
        HableConstants::Gdc => "gdc",
    }
    .into()
}

fn aces_fit_name(f: AcesFit) -> String {
    match f {
        AcesFit::Hill => "hill",
        AcesFit::Narkowicz => "narkowicz",
    }
    .into()
}

/// Every option of the operators, shared ones first; `--help` lists them
/// in this order.
pub static OPTIONS: &[OperatorOption] = &[
    OperatorOption {
        flag: "key",
        value_name: "A",
        help: "Key: the exposed value of a surface at the adaptation luminance (> 0; `auto`: Reinhard 2002's estimate, reinhard and reinhard-local only)",
        heading: "Options of reinhard, reinhard-local, hable, aces, agx, pbr-neutral",
        readers: &[
            Reader {
                operator: "reinhard",
                default: |p| p.reinhard.key.to_string(),
                set: |p, s| {
    p.reinhard.key = s.parse::<Key>()?;
    Ok(())
},
            },
            Reader {
                operator: "reinhard-local",
                default: |p| p.reinhard_local.key.to_string(),
                set: |p, s| {
    p.reinhard_local.key = s.parse::<Key>()?;
    Ok(())
},
            },
            Reader {
                operator: "hable",
                default: |p| p.hable.key.to_string(),
                set: |p, s| {
    p.hable.key = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "aces",
                default: |p| p.aces.key.to_string(),
                set: |p, s| {
    p.aces.key = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "agx",
                default: |p| p.agx.key.to_string(),
                set: |p, s| {
    p.agx.key = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "pbr-neutral",
                default: |p| p.pbr_neutral.key.to_string(),
                set: |p, s| {
    p.pbr_neutral.key = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "white",
        value_name: "W",
        help: "White point: the smallest (scaled, exposed) value shown as white (> 0; reinhard also `max`, `inf`, `auto`)",
        heading: "Options of reinhard, hable",
        readers: &[
            Reader {
                operator: "reinhard",
                default: |p| p.reinhard.white.to_string(),
                set: |p, s| {
    p.reinhard.white = s.parse::<White>()?;
    Ok(())
},
            },
            Reader {
                operator: "hable",
                default: |p| p.hable.white.to_string(),
                set: |p, s| {
    p.hable.white = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "display-adaptation",
        value_name: "CD_M2",
        help: "Adaptation luminance of the display observer, cd/m² (> 0)",
        heading: "Options of naka-rushton, mesopic, pattanaik, ledda",
        readers: &[
            Reader {
                operator: "naka-rushton",
                default: |p| p.naka_rushton.display_mean.to_string(),
                set: |p, s| {
    p.naka_rushton.display_mean = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "mesopic",
                default: |p| p.naka_rushton.display_mean.to_string(),
                set: |p, s| {
    p.naka_rushton.display_mean = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "pattanaik",
                default: |p| p.pattanaik.display_adaptation.to_string(),
                set: |p, s| {
    p.pattanaik.display_adaptation = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "ledda",
                default: |p| p.ledda.display_adaptation.to_string(),
                set: |p, s| {
    p.ledda.display_adaptation = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "display-white",
        value_name: "CD_M2",
        help: "Display white: the luminance of output 1, cd/m² (> 0)",
        heading: "Options of naka-rushton, mesopic, ledda",
        readers: &[
            Reader {
                operator: "naka-rushton",
                default: |p| p.naka_rushton.display_max.to_string(),
                set: |p, s| {
    p.naka_rushton.display_max = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "mesopic",
                default: |p| p.naka_rushton.display_max.to_string(),
                set: |p, s| {
    p.naka_rushton.display_max = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "ledda",
                default: |p| p.ledda.display_white.to_string(),
                set: |p, s| {
    p.ledda.display_white = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "beta",
        value_name: "CD_M2",
        help: "Cone β of the half-saturation σ = β·A^α, cd/m² (> 0; Xie & Stockham 1989: 2.0 to 5.83)",
        heading: "Options of naka-rushton, mesopic, ledda",
        readers: &[
            Reader {
                operator: "naka-rushton",
                default: |p| p.naka_rushton.beta.to_string(),
                set: |p, s| {
    p.naka_rushton.beta = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "mesopic",
                default: |p| p.naka_rushton.beta.to_string(),
                set: |p, s| {
    p.naka_rushton.beta = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "ledda",
                default: |p| p.ledda.beta_cone.to_string(),
                set: |p, s| {
    p.ledda.beta_cone = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "beta-rod",
        value_name: "CD_M2",
        help: "Rod β of σ_rod = β_rod·A_rod^α, scotopic cd/m² (> 0)",
        heading: "Options of mesopic, ledda",
        readers: &[
            Reader {
                operator: "mesopic",
                default: |p| p.mesopic.rod_beta.to_string(),
                set: |p, s| {
    p.mesopic.rod_beta = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "ledda",
                default: |p| match p.ledda.beta_rod {
                    Some(b) => b.to_string(),
                    None => format!(
                        "{:.4} (β·σ_rod/σ_cone, Hunt)",
                        default_rod_beta(p.ledda.beta_cone)
                    ),
                },
                set: |p, s| {
    p.ledda.beta_rod = Some(pos(s)?);
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "alpha",
        value_name: "ALPHA",
        help: "Exponent α of the half-saturation σ = β·A^α (> 0; Xie & Stockham 1989: 0.69)",
        heading: "Options of naka-rushton, mesopic",
        readers: &[
            Reader {
                operator: "naka-rushton",
                default: |p| p.naka_rushton.alpha.to_string(),
                set: |p, s| {
    p.naka_rushton.alpha = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "mesopic",
                default: |p| p.naka_rushton.alpha.to_string(),
                set: |p, s| {
    p.naka_rushton.alpha = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "exponent",
        value_name: "N",
        help: "Scene response exponent n of I^n/(I^n + σ^n) (> 0; Pattanaik 2000: 0.73)",
        heading: "Options of naka-rushton, mesopic",
        readers: &[
            Reader {
                operator: "naka-rushton",
                default: |p| p.naka_rushton.n.to_string(),
                set: |p, s| {
    p.naka_rushton.n = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "mesopic",
                default: |p| p.naka_rushton.n.to_string(),
                set: |p, s| {
    p.naka_rushton.n = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "display-exponent",
        value_name: "M",
        help: "Display observer's response exponent m (> 0)",
        heading: "Options of naka-rushton, mesopic",
        readers: &[
            Reader {
                operator: "naka-rushton",
                default: |p| p.naka_rushton.display_m.to_string(),
                set: |p, s| {
    p.naka_rushton.display_m = pos(s)?;
    Ok(())
},
            },
            Reader {
                operator: "mesopic",
                default: |p| p.naka_rushton.display_m.to_string(),
                set: |p, s| {
    p.naka_rushton.display_m = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "sigma-spatial",
        value_name: "FRACTION",
        help: "Spatial σ_s of the bilateral filter, a fraction of the larger image side (> 0)",
        heading: "Options of durand, ledda",
        readers: &[
            Reader {
                operator: "durand",
                default: |p| p.durand.sigma_spatial.to_string(),
                set: |p, s| {
    p.durand.sigma_spatial = pos32(s)?;
    Ok(())
},
            },
            Reader {
                operator: "ledda",
                default: |p| p.ledda.sigma_spatial.to_string(),
                set: |p, s| {
    p.ledda.sigma_spatial = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "sigma-range",
        value_name: "LOG10",
        help: "Range σ_r of the bilateral filter, log10 luminance (> 0)",
        heading: "Options of durand, ledda",
        readers: &[
            Reader {
                operator: "durand",
                default: |p| p.durand.sigma_range.to_string(),
                set: |p, s| {
    p.durand.sigma_range = pos32(s)?;
    Ok(())
},
            },
            Reader {
                operator: "ledda",
                default: |p| p.ledda.sigma_range.to_string(),
                set: |p, s| {
    p.ledda.sigma_range = pos(s)?;
    Ok(())
},
            },
        ],
    },
    OperatorOption {
        flag: "phi",
        value_name: "PHI",
        help: "Sharpening φ of the centre-surround activity (in [−64, 64]; paper: 8)",
        heading: "Options of reinhard-local",
        readers: &[Reader {
            operator: "reinhard-local",
            default: |p| p.reinhard_local.phi.to_string(),
            set: |p, s| {
    p.reinhard_local.phi = finite32(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "epsilon",
        value_name: "EPS",
        help: "Threshold ε on |V| of the scale selection (≥ 0)",
        heading: "Options of reinhard-local",
        readers: &[Reader {
            operator: "reinhard-local",
            default: |p| p.reinhard_local.epsilon.to_string(),
            set: |p, s| {
    p.reinhard_local.epsilon = finite32(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "scales",
        value_name: "N",
        help: "Number of candidate scales (one Gaussian each; 1 to 64)",
        heading: "Options of reinhard-local",
        readers: &[Reader {
            operator: "reinhard-local",
            default: |p| p.reinhard_local.scales.to_string(),
            set: |p, s| {
    p.reinhard_local.scales = count(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "s-min",
        value_name: "PX",
        help: "Smallest scale s_min, pixels (> 0; σ = s/4)",
        heading: "Options of reinhard-local",
        readers: &[Reader {
            operator: "reinhard-local",
            default: |p| p.reinhard_local.s_min.to_string(),
            set: |p, s| {
    p.reinhard_local.s_min = pos32(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "s-max",
        value_name: "PX",
        help: "Largest scale s_max (the last surround), pixels (≥ s_min, ≤ 8192)",
        heading: "Options of reinhard-local",
        readers: &[Reader {
            operator: "reinhard-local",
            default: |p| p.reinhard_local.s_max.to_string(),
            set: |p, s| {
    p.reinhard_local.s_max = pos32(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "contrast",
        value_name: "RATIO",
        help: "Target contrast of the base layer, a luminance ratio (> 1)",
        heading: "Options of durand",
        readers: &[Reader {
            operator: "durand",
            default: |p| p.durand.contrast.to_string(),
            set: |p, s| {
    p.durand.contrast = above_one32(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "blue-shift",
        value_name: "STRENGTH",
        help: "Blue shift of rod vision toward (1.05, 0.97, 1.27), in [0, 1] (0: grey rods)",
        heading: "Options of mesopic",
        readers: &[Reader {
            operator: "mesopic",
            default: |p| p.mesopic.blue_shift.to_string(),
            set: |p, s| {
    p.mesopic.blue_shift = unit(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "white-factor",
        value_name: "F",
        help: "Reference white as a multiple of the adaptation luminance, scene and display (> 0)",
        heading: "Options of pattanaik",
        readers: &[Reader {
            operator: "pattanaik",
            default: |p| p.pattanaik.white_factor.to_string(),
            set: |p, s| {
    p.pattanaik.white_factor = pos(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "black-factor",
        value_name: "F",
        help: "Reference black as the fraction 1/F of the adaptation luminance (> 0)",
        heading: "Options of pattanaik",
        readers: &[Reader {
            operator: "pattanaik",
            default: |p| p.pattanaik.black_factor.to_string(),
            set: |p, s| {
    p.pattanaik.black_factor = pos(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "color-slope",
        value_name: "BOOL",
        help: "Scale colour saturation by the cone response slope (true/false; false keeps --saturation alone)",
        heading: "Options of pattanaik",
        readers: &[Reader {
            operator: "pattanaik",
            default: |p| p.pattanaik.color_slope.to_string(),
            set: |p, s| {
    p.pattanaik.color_slope = boolean(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "locality",
        value_name: "GAMMA",
        help: "Locality γ of A_local = A_global·(L_filtered/L̄)^γ, in [0, 1] (0: global adaptation only)",
        heading: "Options of ledda",
        readers: &[Reader {
            operator: "ledda",
            default: |p| p.ledda.locality.to_string(),
            set: |p, s| {
    p.ledda.locality = unit(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "exposure-bias",
        value_name: "K",
        help: "Exposure bias, a multiplier on the exposed value (> 0)",
        heading: "Options of hable",
        readers: &[Reader {
            operator: "hable",
            default: |p| p.hable.exposure_bias.to_string(),
            set: |p, s| {
    p.hable.exposure_bias = pos(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "constants",
        value_name: "SET",
        help: "Constant set A..F: blog (Hable 2010 post) or gdc (Hable 2010 talk)",
        heading: "Options of hable",
        readers: &[Reader {
            operator: "hable",
            default: |p| hable_constants_name(p.hable.constants),
            set: |p, s| {
    p.hable.constants = hable_constants(s)?;
    Ok(())
},
        }],
    },
    OperatorOption {
        flag: "fit",
        value_name: "FIT",
        help: "Fit of the ACES rendering: hill (RRT+ODT with matrices) or narkowicz (one curve per channel)",
        heading: "Options of aces",
        readers: &[Reader {
            operator: "aces",
            default: |p| aces_fit_name(p.aces.fit),
            set: |p, s| {
    p.aces.fit = aces_fit(s)?;
    Ok(())
},
        }],
    },
];

/// The option `flag` (without `--`), if it is one of [`OPTIONS`].
pub fn option(flag: &str) -> Option<&'static OperatorOption> {
    OPTIONS.iter().find(|o| o.flag == flag)
}

/// The operator × option × default table (Markdown), one row per operator
/// and option it reads, operators in [`OPERATORS`] order.
pub fn defaults_table() -> String {
    let d = OperatorParams::default();
    let mut s = String::from("| operator | option | default |\n|---|---|---|\n");
    for &op in OPERATORS {
        let mut any = false;
        for o in OPTIONS {
            if let Some(r) = o.reader(op) {
                s += &format!("| {op} | `--{}` | {} |\n", o.flag, (r.default)(&d));
                any = true;
            }
        }
        if !any {
            s += &format!("| {op} | (none) | |\n");
        }
    }
    s
}

/// Why the options given do not make an operator's parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptionError {
    /// The operator does not read the option.
    #[error("--{flag} does not apply to --op {operator} (it is read by: {readers})")]
    NotRead {
        flag: &'static str,
        operator: String,
        readers: String,
    },
    /// The option's value is not one the operator takes.
    #[error("--{flag} {value}: {reason}")]
    Invalid {
        flag: &'static str,
        value: String,
        reason: String,
    },
    #[error(transparent)]
    Unknown(#[from] UnknownOperator),
    /// A flag that is not one of [`OPTIONS`].
    #[error("--{0} is not an operator option")]
    UnknownOption(String),
}

/// The operator options given (on the command line, or in code with
/// [`OperatorOptions::with`]), in the order given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OperatorOptions {
    given: Vec<(&'static OperatorOption, String)>,
}

impl PartialEq for OperatorOption {
    fn eq(&self, other: &Self) -> bool {
        self.flag == other.flag
    }
}

impl std::fmt::Debug for OperatorOption {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "--{}", self.flag)
    }
}

impl OperatorOptions {
    /// These options and `--flag value` (`flag` without `--`).
    pub fn with(mut self, flag: &str, value: &str) -> Result<Self, OptionError> {
        let o = option(flag).ok_or_else(|| OptionError::UnknownOption(flag.to_owned()))?;
        self.given.push((o, value.to_owned()));
        Ok(self)
    }

    /// The flags given (without `--`), in order.
    pub fn flags(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.given.iter().map(|(o, _)| o.flag)
    }

    /// The parameters of `operator`: its defaults, with every option given
    /// applied; an error for an option the operator does not read (naming
    /// the operators that do) or a value it does not take. The ranges that
    /// depend on several parameters are [`crate::build`]'s to check.
    pub fn resolve(&self, operator: &str) -> Result<OperatorParams, OptionError> {
        if !OPERATORS.contains(&operator) {
            return Err(UnknownOperator(operator.to_owned()).into());
        }
        let mut p = OperatorParams::default();
        for (o, value) in &self.given {
            let r = o.reader(operator).ok_or_else(|| OptionError::NotRead {
                flag: o.flag,
                operator: operator.to_owned(),
                readers: o.reader_names(),
            })?;
            (r.set)(&mut p, value).map_err(|reason| OptionError::Invalid {
                flag: o.flag,
                value: value.clone(),
                reason: format!("{operator}: {reason}"),
            })?;
        }
        Ok(p)
    }
}

#[cfg(feature = "cli")]
mod cli {
    use super::{OperatorOptions, OPTIONS};
    use clap::{Arg, ArgAction, ArgMatches, Command, FromArgMatches};

    impl clap::Args for OperatorOptions {
        fn augment_args(mut cmd: Command) -> Command {
            for o in OPTIONS {
                cmd = cmd.arg(
                    Arg::new(o.flag)
                        .long(o.flag)
                        .value_name(o.value_name)
                        .help(o.help)
                        .help_heading(o.heading)
                        .allow_negative_numbers(true)
                        .action(ArgAction::Set),
                );
            }
            cmd.after_long_help(format!(
                "Operator options and their defaults (an option the operator does not read is an error):\n\n{}",
                super::defaults_table()
            ))
        }

        fn augment_args_for_update(cmd: Command) -> Command {
            Self::augment_args(cmd)
        }
    }

    impl FromArgMatches for OperatorOptions {
        fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
            let mut given = Vec::new();
            for o in OPTIONS {
                if let Some(v) = m.get_one::<String>(o.flag) {
                    given.push((o, v.clone()));
                }
            }
            Ok(OperatorOptions { given })
        }

        fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
            *self = Self::from_arg_matches(m)?;
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ledda::LeddaCurve;

    #[test]
    fn every_reader_is_an_operator_in_operator_order_and_the_heading_names_them() {
        for o in OPTIONS {
            let idx: Vec<usize> = o
                .readers
                .iter()
                .map(|r| {
                    OPERATORS
                        .iter()
                        .position(|&n| n == r.operator)
                        .unwrap_or_else(|| panic!("--{}: unknown operator {}", o.flag, r.operator))
                })
                .collect();
            assert!(idx.windows(2).all(|w| w[0] < w[1]), "--{}", o.flag);
            assert_eq!(
                o.heading,
                format!("Options of {}", o.reader_names()),
                "--{}",
                o.flag
            );
        }
        let mut flags: Vec<&str> = OPTIONS.iter().map(|o| o.flag).collect();
        flags.sort_unstable();
        let n = flags.len();
        flags.dedup();
        assert_eq!(flags.len(), n, "a flag is listed twice");
    }

    /// The table's default text, set back through the option, gives the
    /// operator's `Default` parameters: the table shows what the code does.
    #[test]
    fn every_default_shown_is_the_default_the_code_uses() {
        let d = OperatorParams::default();
        for o in OPTIONS {
            for r in o.readers {
                let text = (r.default)(&d);
                let mut p = OperatorParams::default();
                if o.flag == "beta-rod" && r.operator == "ledda" {
                    // Derived from β: the shown number is its value to 4 decimals.
                    let v = text.split(' ').next().unwrap();
                    (r.set)(&mut p, v).unwrap();
                    let (a, b) = (LeddaCurve::new(&p.ledda), LeddaCurve::new(&d.ledda));
                    assert!((a.beta_rod - b.beta_rod).abs() < 1e-4, "{text}");
                    continue;
                }
                (r.set)(&mut p, &text)
                    .unwrap_or_else(|e| panic!("--{} {text} ({}): {e}", o.flag, r.operator));
                assert_eq!(p, d, "--{} {text} ({})", o.flag, r.operator);
            }
        }
    }

    #[test]
    fn an_option_the_operator_does_not_read_names_the_operators_that_do() {
        let o = OperatorOptions::default().with("key", "0.36").unwrap();
        assert_eq!(
            o.resolve("durand").unwrap_err().to_string(),
            "--key does not apply to --op durand (it is read by: reinhard, reinhard-local, hable, aces, agx, pbr-neutral)"
        );
        // An explicit value equal to the default is refused all the same.
        let o = OperatorOptions::default()
            .with("sigma-range", "0.4")
            .unwrap();
        assert_eq!(
            o.resolve("reinhard-local").unwrap_err().to_string(),
            "--sigma-range does not apply to --op reinhard-local (it is read by: durand, ledda)"
        );
        assert!(o.resolve("durand").is_ok());
    }

    #[test]
    fn shared_flags_set_each_operators_own_parameter() {
        let o = OperatorOptions::default().with("key", "0.36").unwrap();
        assert_eq!(
            o.resolve("reinhard-local").unwrap().reinhard_local.key,
            Key::Value(0.36)
        );
        assert_eq!(o.resolve("hable").unwrap().hable.key, 0.36);
        let o = OperatorOptions::default()
            .with("display-white", "300")
            .unwrap();
        assert_eq!(
            o.resolve("naka-rushton").unwrap().naka_rushton.display_max,
            300.0
        );
        assert_eq!(o.resolve("ledda").unwrap().ledda.display_white, 300.0);
        let o = OperatorOptions::default()
            .with("sigma-spatial", "0.05")
            .unwrap();
        assert_eq!(o.resolve("durand").unwrap().durand.sigma_spatial, 0.05);
        assert_eq!(o.resolve("ledda").unwrap().ledda.sigma_spatial, 0.05);
    }

    #[test]
    fn values_an_operator_does_not_take_are_refused() {
        let o = OperatorOptions::default().with("key", "auto").unwrap();
        assert!(o.resolve("reinhard").is_ok());
        assert_eq!(
            o.resolve("hable").unwrap_err().to_string(),
            "--key auto: hable: 'auto' is not a finite number > 0"
        );
        for (flag, bad) in [
            ("beta", "0"),
            ("white", "-1"),
            ("blue-shift", "1.5"),
            ("fit", "filmic"),
            ("contrast", "1"),
            ("scales", "0"),
            ("color-slope", "yes"),
        ] {
            let o = OperatorOptions::default().with(flag, bad).unwrap();
            let op = option(flag).unwrap().readers[0].operator;
            assert!(
                matches!(o.resolve(op), Err(OptionError::Invalid { .. })),
                "--{flag} {bad}"
            );
        }
        assert!(OperatorOptions::default().with("local-key", "1").is_err());
    }

    #[test]
    fn the_table_has_a_row_per_operator_and_option_it_reads() {
        let t = defaults_table();
        let rows = OPTIONS.iter().map(|o| o.readers.len()).sum::<usize>();
        // An operator that reads no option gets one `(none)` row.
        let bare = OPERATORS
            .iter()
            .filter(|&&op| OPTIONS.iter().all(|o| o.reader(op).is_none()))
            .count();
        assert_eq!(t.lines().count(), 2 + rows + bare);
        assert!(t.contains("| reinhard | `--white` | inf |"));
        assert!(t.contains("| hable | `--white` | 11.2 |"));
        assert!(t.contains("| durand | `--sigma-spatial` | 0.02 |"));
        assert!(t.contains("| naka-rushton | `--display-white` | 100 |"));
        assert!(t.contains("| ledda | `--display-white` | 125 |"));
    }

    #[cfg(feature = "cli")]
    #[test]
    fn the_command_line_records_only_the_options_given() {
        use clap::{Args, FromArgMatches};
        let cmd = OperatorOptions::augment_args(clap::Command::new("t"));
        cmd.clone().debug_assert();
        let m = cmd.clone().try_get_matches_from(["t"]).unwrap();
        assert_eq!(
            OperatorOptions::from_arg_matches(&m).unwrap(),
            OperatorOptions::default()
        );
        let m = cmd
            .try_get_matches_from(["t", "--key", "0.18", "--phi", "-2"])
            .unwrap();
        let o = OperatorOptions::from_arg_matches(&m).unwrap();
        assert_eq!(o.flags().collect::<Vec<_>>(), ["key", "phi"]);
        assert_eq!(
            o.resolve("reinhard-local").unwrap().reinhard_local.phi,
            -2.0
        );
    }
}
