//! Debounced foot contacts (paper §2.2, step 2): the ODE model says which
//! feet touch the ground every physics step; a bouncing foot at touchdown
//! or a stance foot unloading while another lifts would change the support
//! polygon for one period and kick the trunk. A foot counts as down for a
//! control period when it touched in at least half of its physics steps.

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Debounce {
    touched: [u32; 6],
    steps: u32,
}

impl Debounce {
    /// Records one physics step's contacts.
    pub fn record(&mut self, contact: &[bool; 6]) {
        for (n, &c) in self.touched.iter_mut().zip(contact) {
            *n += u32::from(c);
        }
        self.steps += 1;
    }

    /// The debounced contacts of the period, and a fresh start for the next.
    pub fn take(&mut self) -> [bool; 6] {
        let steps = self.steps.max(1);
        let out = self.touched.map(|n| 2 * n >= steps && n > 0);
        *self = Debounce::default();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_step_bounce_does_not_count_but_a_majority_does() {
        let mut d = Debounce::default();
        for k in 0..10 {
            let mut c = [false; 6];
            c[0] = k == 3; // one-step touch: noise
            c[1] = k >= 4; // landed during the period: 6 of 10
            c[2] = true;
            d.record(&c);
        }
        assert_eq!(d.take(), [false, true, true, false, false, false]);
        assert_eq!(d.take(), [false; 6], "take starts afresh");
    }
}
