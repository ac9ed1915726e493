//! Grotto's editor (minimal crate root of the view3d branch; replaced in the merge).

pub mod view3d;
