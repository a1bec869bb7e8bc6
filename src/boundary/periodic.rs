//! The periodic wrap as a [`Boundary`] of the step.

use super::Boundary;
use crate::effects::{Effect, Stage};
use crate::error::Result;
use crate::system::System;

/// Wraps every position back into the box `[0, L)` along each periodic axis (a particle that
/// left through one side re-enters through the other). Runs last among the boundaries, so the
/// cell sort sees every particle inside the box.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PeriodicWrap;

impl Boundary for PeriodicWrap {
    fn name(&self) -> &'static str {
        "periodic-wrap"
    }

    fn effects(&self) -> Vec<Effect> {
        vec![Effect::PeriodicWrap]
    }

    fn stage(&self) -> Stage {
        Stage::PeriodicWrap
    }

    fn apply(&mut self, system: &mut System) -> Result<()> {
        let domain = system.domain;
        crate::parallel::for_each_mut(&mut system.particles.position, |r| *r = domain.wrap(*r));
        Ok(())
    }
}
