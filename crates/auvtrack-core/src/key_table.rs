//! The scenario keys a type is read from, as its field docs document them.
//!
//! A scenario file's keys are the serde names of the scenario's types, and
//! a key's unit and meaning are the doc comment of the field it is read
//! into, written once: `#[derive(KeyTable)]` (crate `auvtrack-derive`) makes
//! an implementation of [`KeyTable`] from the fields, their docs and the
//! serde attributes, and a [`KeyVisitor`] walks it (`auvtrack_sim::keys`
//! builds the key reference from it). A doc states the key's unit in
//! `\[…\]` (`/// Radius R \[m\]`); a key without one is dimensionless, or
//! takes the unit of the table it is in (`current.speed` \[m/s\] for
//! `current.speed.mean`).
//!
//! Plain values (numbers, strings, arrays of numbers) have no keys; a list
//! of tables visits its element's keys as `[i]`; an enum of unit variants
//! is a value whose spellings are [`KeyTable::VALUES`].

use alloc::string::String;
use alloc::vec::Vec;

pub use auvtrack_derive::KeyTable;

/// One key of a table: its name, its doc, and what its value holds.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    /// The key's name in the file (serde's).
    pub name: &'static str,
    /// The doc comment of the field it is read into.
    pub doc: &'static str,
    /// The keys of its value, when the value is a table.
    pub keys: fn(&mut dyn KeyVisitor),
    /// The spellings its value accepts, when it is one of a few words.
    pub values: &'static [&'static str],
}

/// Receives the keys of a table, depth first.
pub trait KeyVisitor {
    /// The table has the key `key`.
    fn key(&mut self, key: &Key);
    /// The value is a list whose elements are tables with the keys `keys`
    /// visits (`[i]`); a list of plain values visits none.
    fn items(&mut self, keys: fn(&mut dyn KeyVisitor));
    /// The keys `keys` visits belong to the variant `name` of a table
    /// chosen by its tag (`trajectory.kind = "helix"`), one of `all`.
    fn variant(
        &mut self,
        name: &'static str,
        all: &'static [&'static str],
        keys: fn(&mut dyn KeyVisitor),
    );
}

/// A type a scenario file writes as a value or a table of keys.
pub trait KeyTable {
    /// The spellings a value of this type accepts (an enum of unit
    /// variants); empty for numbers, text and tables.
    const VALUES: &'static [&'static str] = &[];

    /// Tell `visitor` the keys of this type's table; a plain value has none.
    fn visit_keys(visitor: &mut dyn KeyVisitor) {
        let _ = visitor;
    }
}

macro_rules! plain_values {
    ($($ty:ty),*) => { $(impl KeyTable for $ty {})* };
}

plain_values!(f64, f32, u8, u16, u32, u64, usize, i32, i64, bool, String);

impl<T: KeyTable, const N: usize> KeyTable for [T; N] {}

impl<T: KeyTable> KeyTable for Option<T> {
    const VALUES: &'static [&'static str] = T::VALUES;

    fn visit_keys(visitor: &mut dyn KeyVisitor) {
        T::visit_keys(visitor);
    }
}

impl<T: KeyTable> KeyTable for Vec<T> {
    fn visit_keys(visitor: &mut dyn KeyVisitor) {
        visitor.items(T::visit_keys);
    }
}
