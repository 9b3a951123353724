//! Operators by name, and the parameters of all of them in one struct
//! (the command-line options that set them are [`crate::options`]).

use crate::curves::{
    Aces, AcesParams, Agx, AgxParams, Hable, HableParams, PbrNeutral, PbrNeutralParams,
};
use crate::durand::{Durand, DurandParams};
use crate::ledda::{Ledda, LeddaParams};
use crate::mesopic::{Mesopic, MesopicParams};
use crate::naka_rushton::{NakaRushton, NakaRushtonParams};
use crate::params::InvalidParameter;
use crate::pattanaik::{Pattanaik, PattanaikParams};
use crate::photographic::{Photographic, PhotographicParams};
use crate::reinhard::{Reinhard, ReinhardParams};
use crate::reinhard_local::{ReinhardLocal, ReinhardLocalParams};
use crate::ToneMapper;

/// Every operator name, in the order `--help` lists them.
pub const OPERATORS: &[&str] = &[
    "reinhard",
    "reinhard-local",
    "durand",
    "naka-rushton",
    "mesopic",
    "photographic",
    "pattanaik",
    "ledda",
    "hable",
    "aces",
    "agx",
    "pbr-neutral",
];

/// The parameters of every operator; each operator reads its own part.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OperatorParams {
    pub reinhard: ReinhardParams,
    pub reinhard_local: ReinhardLocalParams,
    pub durand: DurandParams,
    pub pattanaik: PattanaikParams,
    pub ledda: LeddaParams,
    pub naka_rushton: NakaRushtonParams,
    /// The mesopic operator also reads `naka_rushton` (its cone path and display).
    pub mesopic: MesopicParams,
    pub photographic: PhotographicParams,
    pub hable: HableParams,
    pub aces: AcesParams,
    pub agx: AgxParams,
    pub pbr_neutral: PbrNeutralParams,
}

/// Why [`build`] made no operator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Unknown(#[from] UnknownOperator),
    #[error(transparent)]
    Invalid(#[from] InvalidParameter),
}

/// An unknown operator name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown operator '{0}' (known: {list})", list = OPERATORS.join(", "))]
pub struct UnknownOperator(pub String);

/// The operator called `name`, with its parameters taken from `params`; an
/// error for an unknown name or a parameter outside its range
/// (reinhard-local, pattanaik, ledda, naka-rushton and mesopic check theirs here; the operators'
/// per-frame guards remain only as a last resort for values set directly).
pub fn build(name: &str, params: &OperatorParams) -> Result<Box<dyn ToneMapper>, BuildError> {
    Ok(match name {
        "reinhard" => Box::new(Reinhard::new(params.reinhard.clone())),
        "reinhard-local" => Box::new(ReinhardLocal::new(params.reinhard_local.clone())?),
        "durand" => Box::new(Durand::new(params.durand.clone())),
        "pattanaik" => {
            params.pattanaik.validate()?;
            Box::new(Pattanaik::new(params.pattanaik.clone()))
        }
        "ledda" => {
            params.ledda.validate()?;
            Box::new(Ledda::new(params.ledda.clone()))
        }
        "naka-rushton" => {
            params.naka_rushton.validate()?;
            Box::new(NakaRushton::new(params.naka_rushton.clone()))
        }
        "mesopic" => {
            params.naka_rushton.validate()?;
            params.mesopic.validate()?;
            Box::new(Mesopic::new(
                params.mesopic.clone(),
                params.naka_rushton.clone(),
            ))
        }
        "photographic" => {
            params.photographic.validate()?;
            Box::new(Photographic::new(params.photographic.clone()))
        }
        "hable" => Box::new(Hable::new(params.hable.clone())),
        "aces" => Box::new(Aces::new(params.aces.clone())),
        "agx" => Box::new(Agx::new(params.agx.clone())),
        "pbr-neutral" => Box::new(PbrNeutral::new(params.pbr_neutral.clone())),
        _ => return Err(UnknownOperator(name.to_owned()).into()),
    })
}
