//! What a shared link, the page's storage and `window.quadlab` carry, typed:
//! the vehicle, the rig, the controller and the scenario. Its JSON form is
//! written and read at those edges only (`share.rs`).

use quadlab_core::control::{ControllerConfig, Scenario};
use quadlab_core::{Params, Rig};

/// The model, controller and scenario flown.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    pub params: Params,
    pub rig: Rig,
    /// The controller's settings, or `None` for the defaults the vehicle's
    /// parameters give (which follow the model as it is edited).
    pub controller: Option<ControllerConfig>,
    /// A built-in scenario (the page offers those alone).
    pub scenario: Scenario,
}

impl Default for Setup {
    fn default() -> Self {
        Setup {
            params: Params::default(),
            rig: Rig::Free,
            controller: None,
            scenario: Scenario::builtin("hover").expect("the built-in hover scenario"),
        }
    }
}

impl Setup {
    /// The controller settings flown: the setup's, or the vehicle's defaults.
    pub fn gains(&self) -> Result<ControllerConfig, String> {
        match &self.controller {
            Some(c) => Ok(c.clone()),
            None => ControllerConfig::for_params(&self.params).map_err(|e| e.to_string()),
        }
    }

    /// Whether the scenario is the sticks' (`manual`: flown without end).
    pub fn manual(&self) -> bool {
        self.scenario.name == "manual"
    }

    /// The setup flying the built-in scenario `name`.
    pub fn with_scenario(mut self, name: &str) -> Result<Setup, String> {
        self.scenario = Scenario::builtin(name).map_err(|e| e.to_string())?;
        Ok(self)
    }
}
