//! The one run: the motion solved, checked and analysed ([`simulate`](simulate::simulate),
//! [`simulate_with_forces`](simulate::simulate_with_forces)) and its summary-only form
//! ([`evaluate_design`](evaluate::evaluate_design)).

pub mod budget;
pub mod evaluate;
pub mod simulate;
