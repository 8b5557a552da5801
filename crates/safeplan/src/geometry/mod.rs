//! Geometry: collision primitives, sphere hierarchies and distance queries.

pub mod shape;

pub use shape::Shape;
