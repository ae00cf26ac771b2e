//! The integration tests, one binary (compiling and linking 34 binaries
//! against the library took most of CI's time). One module per problem
//! class, each in its own file beside this one; `common` holds the synthetic
//! case generator they share.

mod common;

mod audit;
mod bad_input;
mod bounds;
mod case_builder;
mod cli_files;
mod constraints;
mod conventions;
mod evidence;
mod evidence_reference;
mod fit_theta;
mod fixed_object;
mod forward;
mod fuzz_cases;
mod json_schema;
mod line_of_action;
mod measurement_subsets;
mod ntb_ratio;
mod planar;
mod planar_inverse;
mod protocol_json;
mod reconstruct;
mod report;
mod report_browser;
mod rest_positions;
mod rigid3d;
mod scene_road;
mod search;
mod seed_table1;
mod shipped_cases;
mod trajectory_model;
mod tyre_marks;
mod uncertainty;
mod units;
mod validate;
mod validate_fixed;
mod validate_planar;
