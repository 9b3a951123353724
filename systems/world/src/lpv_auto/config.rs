//! The grammar of LPV configurations (`off`, or `gGcCiI[-noocc][-nodamp]`: grid, cascades,
//! iterations, occlusion and dampening off) and the sets `eyelight sweep` measures; each
//! configuration's renderer settings come from the scenario's derivation
//! ([`gi_settings_of`]), so a swept configuration is the one a scenario of the same fields
//! renders.

use crate::renderer::gi_settings_of;
use eyelight_gpu::GiSettings;
use eyelight_scene::scenario::{Gi, RendererSettings};

/// One LPV configuration (`gi: None`: direct light only).
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub name: String,
    pub gi: Option<GiSettings>,
}

impl Config {
    /// `off`, or grid/cascades/iterations with occlusion and dampening.
    /// Its settings are the scenario's (`renderer:` with these fields, the others at their
    /// defaults) through the one derivation, [`gi_settings_of`].
    pub fn lpv(grid: u32, cascades: u32, iterations: u32, occlusion: bool, dampen: bool) -> Config {
        let s = gi_settings_of(&RendererSettings {
            gi: Gi::Lpv,
            grid,
            cascades,
            iterations,
            occlusion,
            dampening: dampen,
            ..RendererSettings::default()
        });
        let mut name = format!("g{grid}c{cascades}i{iterations}");
        if !occlusion {
            name.push_str("-noocc");
        }
        if !dampen {
            name.push_str("-nodamp");
        }
        Config { name, gi: s }
    }

    pub fn off() -> Config {
        Config {
            name: "off".into(),
            gi: None,
        }
    }

    /// Parse a name of the `--configs` grammar.
    pub fn parse(s: &str) -> Result<Config, String> {
        let s = s.trim();
        if s == "off" {
            return Ok(Config::off());
        }
        let bad = || {
            format!("'{s}' is not a configuration (off, or gGcCiI[-noocc][-nodamp], e.g. g32c3i8)")
        };
        let mut parts = s.split('-');
        let head = parts.next().ok_or_else(bad)?;
        let (mut occlusion, mut dampen) = (true, true);
        for p in parts {
            match p {
                "noocc" if occlusion => occlusion = false,
                "nodamp" if dampen => dampen = false,
                _ => return Err(bad()),
            }
        }
        let rest = head.strip_prefix('g').ok_or_else(bad)?;
        let (g, rest) = rest.split_once('c').ok_or_else(bad)?;
        let (c, i) = rest.split_once('i').ok_or_else(bad)?;
        let num = |v: &str| v.parse::<u32>().map_err(|_| bad());
        let (g, c, i) = (num(g)?, num(c)?, num(i)?);
        if !(2..=128).contains(&g) || !g.is_multiple_of(2) {
            return Err(format!("'{s}': the grid must be even, 2..=128"));
        }
        if !(1..=8).contains(&c) {
            return Err(format!("'{s}': cascades must be 1..=8"));
        }
        if i > 64 {
            return Err(format!("'{s}': iterations must be 0..=64"));
        }
        Ok(Config::lpv(g, c, i, occlusion, dampen))
    }
}

/// The default set: `gi off`, the product grid 16/32 × cascades 1/2/3 ×
/// iterations 4/8/16 (occlusion and dampening on), and the default
/// (g32c3i8) with occlusion, dampening or both off.
pub fn default_configs() -> Vec<Config> {
    let mut v = vec![Config::off()];
    for g in [16, 32] {
        for c in [1, 2, 3] {
            for i in [4, 8, 16] {
                v.push(Config::lpv(g, c, i, true, true));
            }
        }
    }
    v.push(Config::lpv(32, 3, 8, false, true));
    v.push(Config::lpv(32, 3, 8, true, false));
    v.push(Config::lpv(32, 3, 8, false, false));
    v
}

/// `gi off` and the full product (72).
pub fn full_configs() -> Vec<Config> {
    let mut v = vec![Config::off()];
    for g in [16, 32] {
        for c in [1, 2, 3] {
            for i in [4, 8, 16] {
                for occ in [true, false] {
                    for damp in [true, false] {
                        v.push(Config::lpv(g, c, i, occ, damp));
                    }
                }
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configuration_names_round_trip() {
        for c in full_configs() {
            assert_eq!(Config::parse(&c.name).unwrap(), c);
        }
        assert!(Config::parse("g15c1i4").is_err());
        assert!(Config::parse("g16c1i4-noocc-noocc").is_err());
        assert_eq!(default_configs().len(), 22);
        assert_eq!(full_configs().len(), 73);
    }

    #[test]
    fn a_configuration_renders_as_the_scenario_of_its_fields() {
        // The sweep's g16c2i4-nodamp is what a scenario with grid 16, cascades 2,
        // iterations 4, dampening off renders: GiSettings' own defaults elsewhere.
        let c = Config::parse("g16c2i4-nodamp").unwrap();
        let s = c.gi.unwrap();
        let d = GiSettings::default();
        assert_eq!((s.config.resolution, s.config.cascades), (16, 2));
        assert_eq!(s.config.blend_cells, d.config.blend_cells.min(4.0));
        assert_eq!(s.propagation.iterations, 4);
        assert!(s.propagation.occlusion && !s.lookup.dampen);
        assert_eq!(s.rsm.size, d.rsm.size);
        assert_eq!(s.config.finest_cell_size, d.config.finest_cell_size);
    }
}
