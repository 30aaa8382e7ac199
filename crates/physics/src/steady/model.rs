//! The composed steady-state wake model: a turbine plus one of each swappable part.

use super::deficit::{BlondelSuperGaussian2020, WakeDeficit};
use super::deflection::{JimenezDeflection, NoDeflection, WakeDeflection};
use super::superposition::{LinearSum, SqrMaxSum, Superposition};
use super::turbulence::{AddedTurbulence, CrespoHernandez, NoAddedTurbulence};
use super::{Inflow, SteadyError, SteadyFarm, SteadyResult};
use crate::{Layout, Turbine};
use std::sync::Arc;

/// An engineering wake model in PyWake's style: a deficit, a deflection, an added-turbulence model
/// and two superpositions (deficits, turbulence), each a small trait object with one job. The model
/// only holds the parts; [`SteadyFarm`] wires them over a layout (PropagateDownwind,
/// docs/physics.md#steady-state-the-wind-farm-model).
///
/// Cloning is cheap (the parts are shared behind `Arc`).
#[derive(Debug, Clone)]
pub struct SteadyWakeModel {
    pub(crate) turbine: Turbine,
    pub(crate) deficit: Arc<dyn WakeDeficit>,
    pub(crate) deflection: Arc<dyn WakeDeflection>,
    pub(crate) turbulence: Arc<dyn AddedTurbulence>,
    pub(crate) deficit_superposition: Arc<dyn Superposition>,
    pub(crate) turbulence_superposition: Arc<dyn Superposition>,
}

impl SteadyWakeModel {
    /// A model with the given turbine and deficit, straight wakes, no added turbulence,
    /// linear deficit superposition and `SqrMaxSum` turbulence superposition. Add the other
    /// parts with the `with_*` methods.
    pub fn new(turbine: Turbine, deficit: impl WakeDeficit + 'static) -> Self {
        Self {
            turbine,
            deficit: Arc::new(deficit),
            deflection: Arc::new(NoDeflection),
            turbulence: Arc::new(NoAddedTurbulence),
            deficit_superposition: Arc::new(LinearSum),
            turbulence_superposition: Arc::new(SqrMaxSum),
        }
    }

    /// The model WindGym's PyWake agent builds (docs/physics.md#steady-state-the-wind-farm-model):
    /// `Blondel_Cathelain_2020` (super-Gaussian deficit on effective ws and TI, linear sum) with
    /// `CrespoHernandez` turbulence (`SqrMaxSum`) and `JimenezWakeDeflection`; rotor-centre
    /// deficits, no blockage. Pair it with [`Inflow::new`], whose TI defaults to the agent's 0.07.
    pub fn pywake_default(turbine: Turbine) -> Self {
        Self::new(turbine, BlondelSuperGaussian2020::default())
            .with_deflection(JimenezDeflection::default())
            .with_turbulence(CrespoHernandez)
    }

    /// Replace the deficit model.
    pub fn with_deficit(mut self, deficit: impl WakeDeficit + 'static) -> Self {
        self.deficit = Arc::new(deficit);
        self
    }

    /// Replace the deflection model.
    pub fn with_deflection(mut self, deflection: impl WakeDeflection + 'static) -> Self {
        self.deflection = Arc::new(deflection);
        self
    }

    /// Replace the added-turbulence model.
    pub fn with_turbulence(mut self, turbulence: impl AddedTurbulence + 'static) -> Self {
        self.turbulence = Arc::new(turbulence);
        self
    }

    /// Replace the deficit superposition.
    pub fn with_superposition(mut self, superposition: impl Superposition + 'static) -> Self {
        self.deficit_superposition = Arc::new(superposition);
        self
    }

    /// Replace the turbulence superposition (its first part is the ambient TI).
    pub fn with_turbulence_superposition(
        mut self,
        superposition: impl Superposition + 'static,
    ) -> Self {
        self.turbulence_superposition = Arc::new(superposition);
        self
    }

    /// The turbine every position of the farm carries.
    pub fn turbine(&self) -> &Turbine {
        &self.turbine
    }

    /// A reusable evaluator of this model over `layout` (see [`SteadyFarm`]).
    pub fn farm(&self, layout: Layout) -> SteadyFarm {
        SteadyFarm::new(self.clone(), layout)
    }

    /// One-off evaluation with yaw in degrees per turbine (allocates; for repeated calls keep a
    /// [`SteadyFarm`]).
    pub fn run(
        &self,
        layout: &Layout,
        inflow: &Inflow,
        yaw_deg: &[f64],
    ) -> Result<SteadyResult, SteadyError> {
        let mut farm = self.farm(layout.clone());
        farm.evaluate(inflow, yaw_deg)?;
        Ok(farm.result())
    }
}
