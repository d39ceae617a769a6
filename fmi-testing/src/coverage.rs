//! What the calls of random sequences did, for every driver (FMI 2.0 CS and
//! ME, FMI 3.0 CS and ME): calls per state, statuses, answers per function,
//! undetermined calls, values and states compared, events. One sequence's
//! coverage is merged into the run's; the run prints [`Coverage::report`]
//! and each driver judges it by its standard's states. (Arrays, not maps:
//! a sequence's coverage outlives its leak check.)

/// Room for the states of either standard's state machine (by index).
pub const MAX_STATES: usize = 12;
/// Room for the functions of either standard's table (by index).
pub const MAX_FUNCTIONS: usize = 48;

/// Why a call may return OK or Error (the `why` of an OK-or-Error expectation).
pub const UNDETERMINED: [&str; 7] = [
    "initialization after wild values",
    "a step after wild values",
    "restoring edited model bytes",
    "restoring a state the model was not in",
    "communication point in the tolerance band",
    "a step beyond any profile's bound",
    "states unknown",
];

const STATUS_NAMES: [&str; 5] = ["OK", "Warning", "Discard", "Error", "Fatal"];

#[derive(Debug, Clone)]
pub struct Coverage {
    pub cases: u64,
    pub calls: u64,
    /// Calls made in each state (the state before the call), by the
    /// driver's state index.
    pub calls_in: [u64; MAX_STATES],
    /// Returned statuses 0..=4 (the same codes in FMI 2.0 and 3.0).
    pub statuses: [u64; 5],
    /// OK and Error answers per function, by the driver's function index.
    pub ok_by_function: [u64; MAX_FUNCTIONS],
    pub error_by_function: [u64; MAX_FUNCTIONS],
    /// Calls whose status the reference could not predict (OK or Error
    /// allowed), by reason ([`UNDETERMINED`]).
    pub undetermined: [u64; UNDETERMINED.len()],
    /// Error results whose message was checked for the names.
    pub messages_checked: u64,
    /// Values read back and compared with what was set (or the start value).
    pub values_compared: u64,
    /// Successful steps (co-simulation) or integrator steps (Model Exchange).
    pub steps_ok: u64,
    pub states_restored: u64,
    pub corrupt_states_accepted: u64,
    /// Corrupted or foreign FMU states refused.
    pub corrupt_states_rejected: u64,
    pub round_trips_compared: u64,
    pub instantiate_null: u64,
    /// Event iterations entered, and of them state events (an indicator
    /// changed sign) and time events (the announced next event time).
    pub events: u64,
    pub state_events: u64,
    pub time_events: u64,
    /// The model asked to stop (terminateSimulation).
    pub terminations: u64,
    /// The model has states, or parameters or inputs of known value.
    pub comparable: bool,
}

impl Default for Coverage {
    fn default() -> Self {
        Coverage {
            cases: 0,
            calls: 0,
            calls_in: [0; MAX_STATES],
            statuses: [0; 5],
            ok_by_function: [0; MAX_FUNCTIONS],
            error_by_function: [0; MAX_FUNCTIONS],
            undetermined: [0; UNDETERMINED.len()],
            messages_checked: 0,
            values_compared: 0,
            steps_ok: 0,
            states_restored: 0,
            corrupt_states_accepted: 0,
            corrupt_states_rejected: 0,
            round_trips_compared: 0,
            instantiate_null: 0,
            events: 0,
            state_events: 0,
            time_events: 0,
            terminations: 0,
            comparable: false,
        }
    }
}

fn add<const N: usize>(a: &mut [u64; N], b: &[u64; N]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
}

impl Coverage {
    /// The coverage of one new sequence.
    pub fn one_case() -> Coverage {
        Coverage { cases: 1, ..Coverage::default() }
    }

    pub fn merge(&mut self, o: &Coverage) {
        self.cases += o.cases;
        self.calls += o.calls;
        add(&mut self.calls_in, &o.calls_in);
        add(&mut self.statuses, &o.statuses);
        add(&mut self.ok_by_function, &o.ok_by_function);
        add(&mut self.error_by_function, &o.error_by_function);
        add(&mut self.undetermined, &o.undetermined);
        self.messages_checked += o.messages_checked;
        self.values_compared += o.values_compared;
        self.steps_ok += o.steps_ok;
        self.states_restored += o.states_restored;
        self.corrupt_states_accepted += o.corrupt_states_accepted;
        self.corrupt_states_rejected += o.corrupt_states_rejected;
        self.round_trips_compared += o.round_trips_compared;
        self.instantiate_null += o.instantiate_null;
        self.events += o.events;
        self.state_events += o.state_events;
        self.time_events += o.time_events;
        self.terminations += o.terminations;
        self.comparable |= o.comparable;
    }

    /// Count one call on an instance: made in state `state` (None: no
    /// instance), of function `function`, answered `status`; `why` if the
    /// reference allowed OK or Error.
    pub fn count(&mut self, state: Option<usize>, function: usize, status: i32, why: Option<&str>) {
        self.calls += 1;
        if let Some(s) = state {
            self.calls_in[s] += 1;
        }
        if (0..=4).contains(&status) {
            self.statuses[status as usize] += 1;
        }
        match status {
            0 => self.ok_by_function[function] += 1,
            3 => self.error_by_function[function] += 1,
            _ => {}
        }
        if let Some(why) = why {
            let i = UNDETERMINED.iter().position(|w| *w == why).expect("a reason of UNDETERMINED");
            self.undetermined[i] += 1;
        }
    }

    /// The calls made on an instance.
    pub fn in_state(&self) -> u64 {
        self.calls_in.iter().sum()
    }

    /// The share of the calls on an instance that were made in state `s` (its index).
    pub fn share_in(&self, s: usize) -> f64 {
        self.calls_in[s] as f64 / self.in_state().max(1) as f64
    }

    /// The share of the calls on an instance whose status was not predicted exactly.
    pub fn share_undetermined(&self) -> f64 {
        self.undetermined.iter().sum::<u64>() as f64 / self.in_state().max(1) as f64
    }

    /// The shares of calls per state (named by `states`, in index order),
    /// the statuses, the undetermined calls, the functions never answered
    /// OK among `functions` (index, name) and what was compared, one line each.
    pub fn report(&self, name: &str, states: &[String], functions: &[(usize, String)]) -> String {
        let pct = |x: u64| 100.0 * x as f64 / self.in_state().max(1) as f64;
        let shares: Vec<String> =
            states.iter().enumerate().map(|(i, s)| format!("{s} {:.1} %", pct(self.calls_in[i]))).collect();
        let statuses: Vec<String> = STATUS_NAMES.iter().zip(self.statuses).map(|(n, k)| format!("{n} {k}")).collect();
        let und: Vec<String> = UNDETERMINED
            .iter()
            .zip(self.undetermined)
            .filter(|(_, n)| *n > 0)
            .map(|(k, n)| format!("{k}: {n}"))
            .collect();
        let never_ok: Vec<&str> =
            functions.iter().filter(|(i, _)| self.ok_by_function[*i] == 0).map(|(_, n)| n.as_str()).collect();
        let refused: Vec<String> = functions
            .iter()
            .filter(|(i, _)| self.error_by_function[*i] > 0)
            .map(|(i, n)| format!("{n} {}", self.error_by_function[*i]))
            .collect();
        format!(
            "{name}: {} cases, {} calls ({} on an instance)\n  calls per state: {}\n  statuses: {}\n  undetermined (OK or Error allowed): {:.2} % [{}]\n  error messages checked: {}, values compared: {}, steps OK: {}, states restored: {}, round trips: {}, corrupted states rejected/accepted: {}/{}\n  events: {} ({} state events, {} time events), the model asked to stop: {}\n  never OK: {never_ok:?}\n  Error answers: {}",
            self.cases,
            self.calls,
            self.in_state(),
            shares.join(", "),
            statuses.join(", "),
            100.0 * self.share_undetermined(),
            und.join(", "),
            self.messages_checked,
            self.values_compared,
            self.steps_ok,
            self.states_restored,
            self.round_trips_compared,
            self.corrupt_states_rejected,
            self.corrupt_states_accepted,
            self.events,
            self.state_events,
            self.time_events,
            self.terminations,
            refused.join(", "),
        )
    }

    /// Panics unless every state of `reached` (index, name) got at least
    /// `min_share` of the calls, and the state `error` (index) less than 10 %.
    pub fn assert_states(&self, reached: &[(usize, String)], min_share: f64, error: usize) {
        for (i, s) in reached {
            assert!(
                self.calls_in[*i] > 0 && self.share_in(*i) >= min_share,
                "state {s}: {:.2} % of the calls: {self:?}",
                100.0 * self.share_in(*i)
            );
        }
        assert!(
            self.share_in(error) < 0.10,
            "{:.1} % of the calls were made in the Error state",
            100.0 * self.share_in(error)
        );
    }
}

/// Which events a run must have handled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Events {
    None,
    /// State events (an event indicator changing sign).
    State,
    /// Time events (the next event time the model announced).
    Time,
    /// The model's request to stop (terminateSimulation).
    Termination,
}

impl Coverage {
    /// Panics unless a run of at least 32 cases saw the events `needs`
    /// asks for, on average one per four sequences at least.
    pub fn assert_events(&self, needs: Events) {
        if self.cases < 32 {
            return;
        }
        let seen = match needs {
            Events::None => return,
            Events::State => self.state_events,
            Events::Time => self.time_events,
            Events::Termination => self.terminations,
        };
        assert!(seen > self.cases / 4, "too few {needs:?} events: {seen} in {} cases", self.cases);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_merge_and_shares() {
        let mut a = Coverage::one_case();
        a.count(Some(1), 2, 0, None);
        a.count(Some(1), 2, 3, Some("states unknown"));
        a.count(None, 5, 3, None);
        let mut total = Coverage::default();
        total.merge(&a);
        total.merge(&a);
        assert_eq!((total.cases, total.calls, total.calls_in[1], total.in_state()), (2, 6, 4, 4));
        assert_eq!((total.ok_by_function[2], total.error_by_function[2], total.error_by_function[5]), (2, 2, 2));
        assert_eq!((total.statuses[0], total.statuses[3]), (2, 4));
        assert_eq!((total.share_in(1), total.share_undetermined()), (1.0, 0.5));
        let r = total.report("m", &["A".into(), "B".into()], &[(2, "f".into()), (7, "g".into())]);
        assert!(r.contains("B 100.0 %") && r.contains("never OK: [\"g\"]") && r.contains("f 2"), "{r}");
    }
}
