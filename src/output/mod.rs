//! What `spacearm simulate` writes: the CSV tables ([`table`]), the PNG
//! figures ([`figures`], drawn with [`plots`]) and the 3-D replay page
//! ([`replay`]).

pub mod figures;
pub mod plots;
pub mod replay;
pub mod table;
