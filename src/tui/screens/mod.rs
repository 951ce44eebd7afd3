//! The screens, one module each (see [`super::screen::Screen`]): a new
//! screen is a new module here.

pub mod end;
pub mod help;
pub mod picker;
pub mod play;
pub mod replay;
