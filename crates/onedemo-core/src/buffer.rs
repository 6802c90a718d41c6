//! The trajectory buffer B of Algorithm 1: FIFO, capacity in transitions.

use crate::seed::Rng;
use crate::trajectory::{Trajectory, TrajectoryError, TrajectoryParts};
use rand::Rng as _;
use std::collections::VecDeque;

/// A stable name for a trajectory in the buffer (monotonic, never reused).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TrajectoryId(pub u64);

/// Errors from the buffer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BufferError {
    /// The trajectory alone is longer than the whole buffer.
    #[error("trajectory of {len} transitions exceeds the buffer capacity of {capacity}")]
    TooLong {
        /// Its length.
        len: usize,
        /// The capacity.
        capacity: usize,
    },
    /// Its sizes differ from the trajectories already stored.
    #[error("trajectory has obs/act dims {found:?}, the buffer holds {expected:?}")]
    Dims {
        /// The buffer's (obs_dim, act_dim).
        expected: (usize, usize),
        /// The trajectory's.
        found: (usize, usize),
    },
    /// Sampling from an empty buffer.
    #[error("the buffer is empty")]
    Empty,
    /// The id was evicted or never existed.
    #[error("no trajectory {0:?} in the buffer")]
    UnknownId(TrajectoryId),
    /// Relabelled rewards were rejected.
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
}

/// One (s, a) pair from each of a set of trajectories: the imitation
/// learner's minibatch (Alg. 1 lines 5–10).
#[derive(Debug, Clone, PartialEq)]
pub struct StepBatch {
    /// Which trajectory each row comes from.
    pub trajectory: Vec<TrajectoryId>,
    /// Time index of each row within its trajectory.
    pub step: Vec<usize>,
    /// rows × obs_dim.
    pub obs: Vec<f32>,
    /// rows × act_dim.
    pub actions: Vec<f32>,
}

/// Uniformly sampled transitions with their current (relabelled) rewards:
/// SAC's minibatch.
#[derive(Debug, Clone, PartialEq)]
pub struct TransitionBatch {
    /// rows × obs_dim.
    pub obs: Vec<f32>,
    /// rows × act_dim.
    pub actions: Vec<f32>,
    /// rows.
    pub rewards: Vec<f32>,
    /// rows × obs_dim: the observation after the action.
    pub next_obs: Vec<f32>,
    /// rows: 1.0 where the transition reached a true terminal state (no
    /// bootstrapping); truncation is not terminal.
    pub terminated: Vec<f32>,
}

/// A buffer's complete state, for checkpoints (serde).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BufferSnapshot {
    capacity: usize,
    next_id: u64,
    items: Vec<(u64, TrajectoryParts)>,
}

/// FIFO buffer of whole trajectories, bounded by a number of transitions.
#[derive(Debug, Clone)]
pub struct TrajectoryBuffer {
    capacity: usize,
    items: VecDeque<(TrajectoryId, Trajectory)>,
    transitions: usize,
    next_id: u64,
    dims: Option<(usize, usize)>,
}

impl TrajectoryBuffer {
    /// An empty buffer holding at most `capacity` transitions.
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity,
            items: VecDeque::new(),
            transitions: 0,
            next_id: 0,
            dims: None,
        }
    }

    /// Adds a trajectory, evicting the oldest ones until it fits.
    pub fn push(&mut self, tr: Trajectory) -> Result<TrajectoryId, BufferError> {
        if tr.len() > self.capacity {
            return Err(BufferError::TooLong {
                len: tr.len(),
                capacity: self.capacity,
            });
        }
        let dims = (tr.obs_dim(), tr.act_dim());
        match self.dims {
            Some(expected) if expected != dims => {
                return Err(BufferError::Dims {
                    expected,
                    found: dims,
                });
            }
            _ => self.dims = Some(dims),
        }
        while self.transitions + tr.len() > self.capacity {
            if let Some((_, old)) = self.items.pop_front() {
                self.transitions -= old.len();
            }
        }
        let id = TrajectoryId(self.next_id);
        self.next_id += 1;
        self.transitions += tr.len();
        self.items.push_back((id, tr));
        Ok(id)
    }

    /// The whole state (trajectories, ids, capacity) for a checkpoint.
    pub fn snapshot(&self) -> BufferSnapshot {
        BufferSnapshot {
            capacity: self.capacity,
            next_id: self.next_id,
            items: self
                .items
                .iter()
                .map(|(id, t)| (id.0, t.clone().into_parts()))
                .collect(),
        }
    }

    /// Rebuilds a buffer from [`Self::snapshot`], validating every trajectory.
    pub fn restore(s: BufferSnapshot) -> Result<Self, BufferError> {
        let mut b = Self::new(s.capacity);
        for (id, parts) in s.items {
            let tr = Trajectory::new(parts)?;
            b.next_id = id;
            b.push(tr)?;
        }
        b.next_id = b.next_id.max(s.next_id);
        Ok(b)
    }

    /// Number of trajectories held.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when no trajectory is held.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Number of transitions held.
    pub fn transitions(&self) -> usize {
        self.transitions
    }

    /// Capacity in transitions.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The trajectories, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = (TrajectoryId, &Trajectory)> {
        self.items.iter().map(|(id, t)| (*id, t))
    }

    /// Looks a trajectory up by id.
    pub fn get(&self, id: TrajectoryId) -> Option<&Trajectory> {
        self.position(id).map(|p| &self.items[p].1)
    }

    fn position(&self, id: TrajectoryId) -> Option<usize> {
        // Ids are increasing along the deque: binary search.
        self.items.binary_search_by_key(&id, |(i, _)| *i).ok()
    }

    /// Overwrites the rewards of one trajectory (relabelling, docs/algorithm.md).
    pub fn set_rewards(&mut self, id: TrajectoryId, rewards: Vec<f32>) -> Result<(), BufferError> {
        let p = self.position(id).ok_or(BufferError::UnknownId(id))?;
        self.items[p].1.set_rewards(rewards)?;
        Ok(())
    }

    /// Overwrites the actions of one trajectory (T × act_dim): an explorer's
    /// imitation labels, written into a copy of B
    /// ([`crate::algorithm::Explorer::imitation_buffer`]).
    pub fn set_actions(&mut self, id: TrajectoryId, actions: Vec<f32>) -> Result<(), BufferError> {
        let p = self.position(id).ok_or(BufferError::UnknownId(id))?;
        self.items[p].1.set_actions(actions)?;
        Ok(())
    }

    /// Writes `reward` at the terminal transition of `id` and 0 elsewhere:
    /// the diversity reward of Eq. 6 (docs/algorithm.md).
    pub fn set_terminal_reward(
        &mut self,
        id: TrajectoryId,
        reward: f32,
    ) -> Result<(), BufferError> {
        let len = self.get(id).ok_or(BufferError::UnknownId(id))?.len();
        let mut rewards = vec![0.0; len];
        rewards[len - 1] = reward;
        self.set_rewards(id, rewards)
    }

    /// `n` trajectory ids drawn uniformly with replacement.
    pub fn sample_ids(&self, n: usize, rng: &mut Rng) -> Result<Vec<TrajectoryId>, BufferError> {
        if self.items.is_empty() {
            return Err(BufferError::Empty);
        }
        Ok((0..n)
            .map(|_| self.items[rng.random_range(0..self.items.len())].0)
            .collect())
    }

    /// For each id, one (s_k, a_k) with k uniform over that trajectory.
    pub fn sample_steps(
        &self,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<StepBatch, BufferError> {
        let (od, ad) = self.dims.ok_or(BufferError::Empty)?;
        let mut b = StepBatch {
            trajectory: Vec::with_capacity(ids.len()),
            step: Vec::with_capacity(ids.len()),
            obs: Vec::with_capacity(ids.len() * od),
            actions: Vec::with_capacity(ids.len() * ad),
        };
        for &id in ids {
            let tr = self.get(id).ok_or(BufferError::UnknownId(id))?;
            let k = rng.random_range(0..tr.len());
            b.trajectory.push(id);
            b.step.push(k);
            b.obs.extend_from_slice(tr.obs(k));
            b.actions.extend_from_slice(tr.action(k));
        }
        Ok(b)
    }

    /// `n` transition locations (trajectory, step k: the transition
    /// s_k → s_{k+1}) drawn uniformly over all stored transitions, in B's
    /// order: for explorers that build their own batch (goal relabelling).
    pub fn sample_locations(
        &self,
        n: usize,
        rng: &mut Rng,
    ) -> Result<Vec<(TrajectoryId, usize)>, BufferError> {
        if self.transitions == 0 {
            return Err(BufferError::Empty);
        }
        let mut flat: Vec<usize> = (0..n)
            .map(|_| rng.random_range(0..self.transitions))
            .collect();
        flat.sort_unstable();
        let mut out = Vec::with_capacity(n);
        // One sweep over the trajectories, since the indices are sorted.
        let mut it = self.items.iter();
        let mut cur = it.next();
        let mut start = 0;
        for idx in flat {
            while let Some((_, tr)) = cur {
                if idx < start + tr.len() {
                    break;
                }
                start += tr.len();
                cur = it.next();
            }
            let Some((id, _)) = cur else { break };
            out.push((*id, idx - start));
        }
        Ok(out)
    }

    /// `n` transitions drawn uniformly over all stored transitions, terminal
    /// ones included (the authors' code dropped them: docs/reference-code.md 1).
    pub fn sample_transitions(
        &self,
        n: usize,
        rng: &mut Rng,
    ) -> Result<TransitionBatch, BufferError> {
        let (od, ad) = self.dims.ok_or(BufferError::Empty)?;
        let locations = self.sample_locations(n, rng)?;
        let mut b = TransitionBatch {
            obs: Vec::with_capacity(n * od),
            actions: Vec::with_capacity(n * ad),
            rewards: Vec::with_capacity(n),
            next_obs: Vec::with_capacity(n * od),
            terminated: Vec::with_capacity(n),
        };
        for (id, k) in locations {
            let tr = self.get(id).ok_or(BufferError::UnknownId(id))?;
            b.obs.extend_from_slice(tr.obs(k));
            b.actions.extend_from_slice(tr.action(k));
            b.rewards.push(tr.rewards()[k]);
            b.next_obs.extend_from_slice(tr.obs(k + 1));
            b.terminated
                .push(if tr.ends_terminally_at(k) { 1.0 } else { 0.0 });
        }
        Ok(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::Seeds;
    use crate::trajectory::tests::toy;

    #[test]
    fn snapshot_round_trip_keeps_ids_and_order() {
        let mut b = TrajectoryBuffer::new(10);
        b.push(toy(4, 2, 1)).expect("push");
        let keep = b.push(toy(4, 2, 1)).expect("push");
        b.push(toy(3, 2, 1)).expect("push");
        b.set_terminal_reward(keep, 5.0).expect("relabel");
        let json = serde_json::to_string(&b.snapshot()).expect("serialise");
        let r = TrajectoryBuffer::restore(serde_json::from_str(&json).expect("parse"))
            .expect("restore");
        assert_eq!(r.snapshot(), b.snapshot());
        assert_eq!(r.get(keep), b.get(keep));
        let mut b2 = b.clone();
        let mut r2 = r;
        assert_eq!(
            b2.push(toy(2, 2, 1)).expect("push"),
            r2.push(toy(2, 2, 1)).expect("push")
        );
    }

    #[test]
    fn fifo_eviction_by_transitions() {
        let mut b = TrajectoryBuffer::new(10);
        let a = b.push(toy(4, 2, 1)).expect("push");
        let c = b.push(toy(4, 2, 1)).expect("push");
        assert_eq!(b.transitions(), 8);
        let d = b.push(toy(3, 2, 1)).expect("push");
        assert_eq!(b.len(), 2, "the oldest was evicted");
        assert!(b.get(a).is_none());
        assert!(b.get(c).is_some() && b.get(d).is_some());
        assert_eq!(b.transitions(), 7);
        assert!(matches!(
            b.push(toy(11, 2, 1)),
            Err(BufferError::TooLong { .. })
        ));
        assert!(matches!(
            b.push(toy(2, 3, 1)),
            Err(BufferError::Dims { .. })
        ));
    }

    #[test]
    fn terminal_reward_reaches_sampled_transitions() {
        let mut b = TrajectoryBuffer::new(1000);
        let ids: Vec<_> = (0..5)
            .map(|_| b.push(toy(20, 3, 2)).expect("push"))
            .collect();
        for (i, id) in ids.iter().enumerate() {
            b.set_terminal_reward(*id, 10.0 + i as f32)
                .expect("relabel");
        }
        let mut rng = Seeds::new(3).rng("sample");
        let batch = b.sample_transitions(2000, &mut rng).expect("sample");
        let nonzero = batch.rewards.iter().filter(|r| **r != 0.0).count();
        // 5 of 100 transitions are terminal: expect about 100 of 2000.
        assert!(
            (50..160).contains(&nonzero),
            "non-zero rewards sampled: {nonzero}"
        );
        assert!(batch.rewards.iter().all(|r| *r == 0.0 || *r >= 10.0));
    }

    #[test]
    fn step_batch_rows_come_from_their_trajectory() {
        let mut b = TrajectoryBuffer::new(1000);
        for t in [5, 9, 13] {
            b.push(toy(t, 2, 1)).expect("push");
        }
        let mut rng = Seeds::new(1).rng("s");
        let ids = b.sample_ids(20, &mut rng).expect("ids");
        let batch = b.sample_steps(&ids, &mut rng).expect("steps");
        for (r, (id, k)) in batch.trajectory.iter().zip(&batch.step).enumerate() {
            let tr = b.get(*id).expect("present");
            assert_eq!(&batch.obs[r * 2..r * 2 + 2], tr.obs(*k));
            assert_eq!(&batch.actions[r..r + 1], tr.action(*k));
        }
        assert!(matches!(
            TrajectoryBuffer::new(5).sample_ids(1, &mut rng),
            Err(BufferError::Empty)
        ));
    }
}
