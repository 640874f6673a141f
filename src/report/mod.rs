//! What a run prints and writes: Table 2 rows as text or JSON, the CSV trace
//! and the SVG plot.
pub mod plot;
pub mod table;
pub mod trace;

pub use table::{plant_table, table};
pub mod robot_svg;
pub mod view;
