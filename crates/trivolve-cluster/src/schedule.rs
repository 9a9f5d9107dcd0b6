//! The scheduler's decisions as pure functions: which worker an island
//! without one goes to, and which islands move at an epoch boundary. Loads
//! and capacities in, placements and moves out; the engine applies them
//! (sends the epochs and `DropJob`s, records the events).
//!
//! Nothing here reads a clock, a channel or the store, and nothing here
//! decides what an island computes: only where it runs. A worker's capacity
//! (its threads' worth of islands) comes from [`crate::placement`].

use std::collections::BTreeMap;

use crate::engine::WorkerId;
use crate::placement::{crowding, roomiest};

/// What one worker holds and can take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Load {
    /// Islands assigned to it, over every job.
    pub islands: usize,
    /// Its threads' worth of islands (`Placement::capacity`).
    pub capacity: f64,
}

/// Every attached worker's [`Load`].
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Loads(BTreeMap<WorkerId, Load>);

impl Loads {
    /// Workers with their capacities, holding nothing yet.
    pub(crate) fn new(workers: impl IntoIterator<Item = (WorkerId, f64)>) -> Loads {
        Loads(workers.into_iter().map(|(w, capacity)| (w, Load { islands: 0, capacity })).collect())
    }

    /// Counts one island held by `worker` (ignored for a worker not attached).
    pub(crate) fn hold(&mut self, worker: WorkerId) {
        if let Some(l) = self.0.get_mut(&worker) {
            l.islands += 1;
        }
    }

    fn release(&mut self, worker: WorkerId) {
        if let Some(l) = self.0.get_mut(&worker) {
            l.islands = l.islands.saturating_sub(1);
        }
    }

    /// The worker with the most room for one more island among those `ok`
    /// accepts ([`roomiest`]: fewest islands per threads' worth after taking
    /// it; ties: fewer islands, then the older session).
    pub(crate) fn roomiest(&self, ok: impl Fn(WorkerId) -> bool) -> Option<WorkerId> {
        roomiest(self.0.iter().filter(|&(&w, _)| ok(w)).map(|(&w, l)| (w, l.islands, l.capacity)))
    }

    fn crowding_with(&self, worker: WorkerId, extra: usize) -> f64 {
        self.0.get(&worker).map_or(f64::INFINITY, |l| crowding(l.islands + extra, l.capacity))
    }
}

/// Places every island of a job that has no worker (`None`, in island
/// order) on the roomiest worker, counting each in `loads` as it goes.
/// Returns `(island, worker)` for the islands placed; with no worker at all,
/// nothing is placed.
pub(crate) fn place(loads: &mut Loads, islands: &[Option<WorkerId>]) -> Vec<(usize, WorkerId)> {
    let mut placed = Vec::new();
    for (i, w) in islands.iter().enumerate() {
        if w.is_some() {
            continue;
        }
        let Some(to) = loads.roomiest(|_| true) else { break };
        loads.hold(to);
        placed.push((i, to));
    }
    placed
}

/// An island of a running job, as rebalancing sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Placed {
    pub worker: Option<WorkerId>,
    /// Its latest checkpoint is of the epoch about to run: it can move
    /// without replaying anything.
    pub fresh_checkpoint: bool,
}

/// A decision of [`rebalance`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Rebalance {
    /// The island runs on `to` from now on (`from` drops it).
    Move { island: usize, from: WorkerId, to: WorkerId },
    /// The island should move but would have to replay: it asks for a
    /// checkpoint after its next epoch instead, and moves then.
    WantCheckpoint { island: usize },
}

/// At an epoch boundary: moves islands from crowded workers to roomier ones
/// (how a worker that joined mid-run gets its share), in island order, each
/// move counted in `loads` before the next is decided. An island moves only
/// when that leaves it strictly less crowded than it was, and only right
/// after a checkpoint.
pub(crate) fn rebalance(loads: &mut Loads, islands: &[Placed]) -> Vec<Rebalance> {
    let mut out = Vec::new();
    for (i, p) in islands.iter().enumerate() {
        let Some(from) = p.worker else { continue };
        let Some(to) = loads.roomiest(|_| true) else { break };
        if to == from || loads.crowding_with(to, 1) >= loads.crowding_with(from, 0) {
            continue;
        }
        if !p.fresh_checkpoint {
            out.push(Rebalance::WantCheckpoint { island: i });
            continue;
        }
        loads.release(from);
        loads.hold(to);
        out.push(Rebalance::Move { island: i, from, to });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loads(workers: &[(WorkerId, f64, usize)]) -> Loads {
        let mut l = Loads::new(workers.iter().map(|&(w, c, _)| (w, c)));
        for &(w, _, n) in workers {
            for _ in 0..n {
                l.hold(w);
            }
        }
        l
    }

    fn placed(workers: &[WorkerId], fresh: bool) -> Vec<Placed> {
        workers.iter().map(|&w| Placed { worker: Some(w), fresh_checkpoint: fresh }).collect()
    }

    #[test]
    fn a_new_job_spreads_over_equal_workers_the_older_first() {
        let mut l = loads(&[(1, 1.0, 0), (2, 1.0, 0), (3, 1.0, 0)]);
        assert_eq!(place(&mut l, &[None; 4]), [(0, 1), (1, 2), (2, 3), (3, 1)]);
        assert_eq!(l, loads(&[(1, 1.0, 2), (2, 1.0, 1), (3, 1.0, 1)]));
    }

    #[test]
    fn placement_follows_capacity_and_what_other_jobs_hold() {
        // A four-thread worker takes four islands for the one-thread worker's one.
        let mut l = loads(&[(1, 1.0, 0), (2, 4.0, 0)]);
        let got: Vec<WorkerId> = place(&mut l, &[None; 5]).into_iter().map(|(_, w)| w).collect();
        assert_eq!(got.iter().filter(|&&w| w == 2).count(), 4, "{got:?}");
        // A worker busy with another job's islands gets the new job's last.
        let mut l = loads(&[(1, 1.0, 2), (2, 1.0, 0)]);
        assert_eq!(place(&mut l, &[None, None]), [(0, 2), (1, 2)]);
    }

    #[test]
    fn islands_of_a_lost_worker_go_to_the_roomiest_others_and_the_rest_stay() {
        // Worker 2 is gone: it is no longer among the loads, its islands have no worker.
        let mut l = loads(&[(1, 1.0, 1), (3, 1.0, 0)]);
        let islands = [Some(1), None, None, None];
        assert_eq!(place(&mut l, &islands), [(1, 3), (2, 1), (3, 3)]);
    }

    #[test]
    fn with_no_worker_nothing_is_placed_or_moved() {
        let mut l = Loads::default();
        assert!(place(&mut l, &[None, None]).is_empty());
        assert!(rebalance(&mut l, &placed(&[1, 1], true)).is_empty());
    }

    #[test]
    fn a_joining_worker_gets_its_share_right_after_a_checkpoint() {
        let mut l = loads(&[(1, 1.0, 4), (2, 1.0, 0)]);
        let moves = rebalance(&mut l, &placed(&[1, 1, 1, 1], true));
        assert_eq!(
            moves,
            [Rebalance::Move { island: 0, from: 1, to: 2 }, Rebalance::Move { island: 1, from: 1, to: 2 }]
        );
        assert_eq!(l, loads(&[(1, 1.0, 2), (2, 1.0, 2)]));
        // Balanced now: a second boundary moves nothing.
        let after = [1, 2, 1, 2].map(|w| Placed { worker: Some(w), fresh_checkpoint: true });
        assert!(rebalance(&mut l, &after).is_empty());
    }

    #[test]
    fn without_a_fresh_checkpoint_an_island_asks_for_one_instead_of_moving() {
        let mut l = loads(&[(1, 1.0, 2), (2, 1.0, 0)]);
        let before = l.clone();
        let moves = rebalance(&mut l, &placed(&[1, 1], false));
        assert_eq!(moves, [Rebalance::WantCheckpoint { island: 0 }, Rebalance::WantCheckpoint { island: 1 }]);
        assert_eq!(l, before, "nothing moved");
    }

    #[test]
    fn a_move_must_leave_the_island_strictly_less_crowded() {
        // 3 islands on two one-thread workers (2 and 1): moving one would make 2 and 1 again.
        let mut l = loads(&[(1, 1.0, 2), (2, 1.0, 1)]);
        assert!(rebalance(&mut l, &placed(&[1, 2, 1], true)).is_empty());
        // A hog measured at one thread's worth gives islands to a two-thread
        // worker until that one is as crowded: 3 + 1 become 1 + 3.
        let mut l = loads(&[(1, 1.0, 3), (2, 2.0, 1)]);
        let moves = rebalance(&mut l, &placed(&[1, 1, 1, 2], true));
        assert_eq!(
            moves,
            [Rebalance::Move { island: 0, from: 1, to: 2 }, Rebalance::Move { island: 1, from: 1, to: 2 }]
        );
        assert_eq!(l, loads(&[(1, 1.0, 1), (2, 2.0, 3)]));
    }

    #[test]
    fn roomiest_skips_the_workers_a_filter_refuses() {
        let l = loads(&[(1, 1.0, 0), (2, 1.0, 3)]);
        assert_eq!(l.roomiest(|_| true), Some(1));
        assert_eq!(l.roomiest(|w| w != 1), Some(2));
        assert_eq!(l.roomiest(|_| false), None);
    }
}
