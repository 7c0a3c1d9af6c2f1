//! The value checks every key goes through: a number, a vector or a count, in its range or
//! an error naming the file, the line and the key. One generic check serves all three.

use glam::DVec3;
use std::ops::Range;

use super::{Ctx, Field, Num, V3};
use crate::error::Result;
use crate::model::scene::rules::{self, Rule};

impl Ctx<'_> {
    /// The field's value if `ok` accepts it, the default if it is absent, else an error
    /// "key: expected E, found V".
    fn checked<T: Copy>(
        &self,
        found: Option<(T, Range<usize>)>,
        key: &str,
        default: T,
        ok: impl Fn(T) -> bool,
        expected: &str,
        show: impl Fn(T) -> String,
    ) -> Result<T> {
        let Some((value, span)) = found else { return Ok(default) };
        if ok(value) {
            Ok(value)
        } else {
            Err(self.error(&span, key, format!("expected {expected}, found {}", show(value))))
        }
    }

    pub(super) fn number(
        &self,
        field: &Field<Num>,
        key: &str,
        default: f64,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64> {
        let found = field.as_ref().map(|s| (s.get_ref().0, s.span()));
        self.checked(found, key, default, ok, expected, |v| v.to_string())
    }

    pub(super) fn vector(
        &self,
        field: &Field<V3>,
        key: &str,
        default: DVec3,
        ok: impl Fn(DVec3) -> bool,
        expected: &str,
    ) -> Result<DVec3> {
        let found = field.as_ref().map(|s| (s.get_ref().0, s.span()));
        self.checked(found, key, default, ok, expected, |v| format!("{:?}", v.to_array()))
    }

    pub(super) fn color(&self, field: &Field<V3>, key: &str, default: DVec3) -> Result<DVec3> {
        self.vector_rule(field, key, default, rules::COLOUR)
    }

    /// A number checked by a rule of `scene::rules`.
    pub(super) fn number_rule(
        &self,
        field: &Field<Num>,
        key: &str,
        default: f64,
        rule: Rule<f64>,
    ) -> Result<f64> {
        self.number(field, key, default, rule.ok, rule.expected)
    }

    /// A vector checked by a rule of `scene::rules`.
    pub(super) fn vector_rule(
        &self,
        field: &Field<V3>,
        key: &str,
        default: DVec3,
        rule: Rule<DVec3>,
    ) -> Result<DVec3> {
        self.vector(field, key, default, rule.ok, rule.expected)
    }

    pub(super) fn count(
        &self,
        field: &Field<u32>,
        key: &str,
        default: u32,
        min: u32,
        max: u32,
    ) -> Result<u32> {
        let expected = rules::count_expected(min, max);
        let found = field.as_ref().map(|s| (*s.get_ref(), s.span()));
        self.checked(
            found,
            key,
            default,
            |v| (min..=max).contains(&v),
            &expected,
            |v| v.to_string(),
        )
    }
}
