//! The curious explorer (`explorer = "icm_sac"`): SAC on an ICM curiosity
//! bonus (Pathak et al. 2017), optionally mixed with the diversity reward
//! (`[icm]`, `onedemo_sac::curious`) — Fig. 3's One-Shot Imitation + ICM
//! and Fig. 5's "ICM" and "diversity + ICM".

use super::{
    ExplorerEntry, ExplorerError, ExplorerKind, ExplorerSettings, ExplorerState, RunExplorer,
};
use burn::prelude::*;
use onedemo_core::checkpoint::CheckpointError;
use onedemo_core::env::EnvSpec;
use onedemo_core::seed::Seeds;
use onedemo_nn::checkpoint::{load_module, load_optimizer, save_module, save_optimizer};
use onedemo_nn::init::seeded;
use onedemo_sac::Sac;
use onedemo_sac::curious::CuriousSac;
use std::path::Path;

pub(super) const ENTRY: ExplorerEntry = ExplorerEntry {
    kind: ExplorerKind::IcmSac,
    validate: super::no_time_fraction,
    build,
    load,
};

fn build(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    seeds: &Seeds,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let sac = Sac::new(
        spec.obs_dim,
        spec.act_dim,
        settings.sac.clone(),
        &seeds.child("sac"),
    );
    let device = Device::flex().autodiff();
    let mut icm = settings.icm.icm(spec.obs_dim, spec.act_dim).init(&device);
    icm.nets = seeded(icm.nets, &mut seeds.rng("icm-init"));
    Ok(Box::new(CuriousSac::new(
        sac,
        icm,
        settings.icm.weights(),
        device,
    )))
}

fn load(
    settings: &ExplorerSettings<'_>,
    spec: &EnvSpec,
    dir: &Path,
    _: ExplorerState,
) -> Result<Box<dyn RunExplorer>, ExplorerError> {
    let sac = Sac::load(&dir.join("sac"))?;
    let device = Device::flex().autodiff();
    let mut icm = settings.icm.icm(spec.obs_dim, spec.act_dim).init(&device);
    icm.nets = load_module(icm.nets.clone(), &dir.join("icm.bpk"))?;
    let optim = load_optimizer(icm.optimizer().clone(), &dir.join("icm_optim.bpk"))?;
    icm.set_optimizer(optim);
    Ok(Box::new(CuriousSac::new(
        sac,
        icm,
        settings.icm.weights(),
        device,
    )))
}

impl RunExplorer for CuriousSac {
    fn sac(&self) -> Option<&Sac> {
        Some(&self.sac)
    }

    fn sac_mut(&mut self) -> Option<&mut Sac> {
        Some(&mut self.sac)
    }

    fn save(&self, dir: &Path, _: &mut ExplorerState) -> Result<(), CheckpointError> {
        self.sac.save(&dir.join("sac"))?;
        save_module(&self.icm.nets, &dir.join("icm.bpk"))?;
        save_optimizer(self.icm.optimizer(), &dir.join("icm_optim.bpk"))?;
        Ok(())
    }
}
