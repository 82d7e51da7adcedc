//! The document and the types the server parses name the same fields: for every request
//! object of `api/openapi.yaml`, its properties are exactly the serde fields of the Rust type
//! the server reads it into (taken from serde's own derive, so a field added to a type and not
//! to the document, or the other way round, fails here). Bounds and cross-field rules are
//! checked against the live server by `scripts/api_contract.sh` (Schemathesis).

use serde::de::{self, Deserialize, Visitor};
use serde_json::Value;
use smpc_api::types::{FleetSpec, ObstaclesSpec, RobotPose, SolveRequest, StepRequest, TrackSpec};
use smpc_formulations::prelude::*;

/// A deserializer that answers nothing and records the field names a derived struct asks for.
struct FieldNames(Option<&'static [&'static str]>);

#[derive(Debug)]
struct Captured;

impl std::fmt::Display for Captured {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("captured")
    }
}
impl std::error::Error for Captured {}
impl de::Error for Captured {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        Captured
    }
}

impl<'de> de::Deserializer<'de> for &mut FieldNames {
    type Error = Captured;
    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> std::result::Result<V::Value, Captured> {
        Err(Captured)
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> std::result::Result<V::Value, Captured> {
        self.0 = Some(fields);
        Err(Captured)
    }
    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

/// The serde field names of a derived struct, sorted.
fn fields_of<'de, T: Deserialize<'de>>() -> Vec<String> {
    let mut names = FieldNames(None);
    let _ = T::deserialize(&mut names);
    let mut fields: Vec<String> = names
        .0
        .expect("a derived struct asks for its fields")
        .iter()
        .map(|f| f.to_string())
        .collect();
    fields.sort();
    fields
}

fn document() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
        .expect("openapi.yaml");
    serde_yaml::from_str(&text).expect("openapi.yaml parses")
}

/// The object at a JSON pointer into the document, following a `$ref` at its end.
fn object_at<'a>(doc: &'a Value, pointer: &str) -> &'a Value {
    let v = doc
        .pointer(pointer)
        .unwrap_or_else(|| panic!("{pointer} is in the document"));
    match v.get("$ref").and_then(Value::as_str) {
        Some(r) => object_at(doc, r.trim_start_matches('#')),
        None => v,
    }
}

/// The properties of the object at `pointer`, without `kind` (a tag, not a field).
fn properties_at(doc: &Value, pointer: &str) -> Vec<String> {
    let object = object_at(doc, pointer);
    assert_eq!(
        object.get("additionalProperties"),
        Some(&Value::Bool(false)),
        "{pointer}: the server refuses unknown fields, so the document must too"
    );
    let mut names: Vec<String> = object["properties"]
        .as_object()
        .unwrap_or_else(|| panic!("{pointer} has properties"))
        .keys()
        .filter(|k| *k != "kind")
        .cloned()
        .collect();
    names.sort();
    names
}

/// Every request object of the document, with the fields of the type the server reads.
fn request_objects() -> Vec<(&'static str, Vec<String>)> {
    vec![
        ("/components/schemas/FleetSpec", fields_of::<FleetSpec>()),
        (
            "/components/schemas/StepRequest",
            fields_of::<StepRequest>(),
        ),
        (
            "/components/schemas/SolveRequest",
            fields_of::<SolveRequest>(),
        ),
        ("/components/schemas/RobotPose", fields_of::<RobotPose>()),
        (
            "/components/schemas/FleetSpec/properties/tracks/items",
            fields_of::<TrackSpec>(),
        ),
        ("/components/schemas/Point", fields_of::<Point>()),
        ("/components/schemas/Circle", fields_of::<Circle>()),
        ("/components/schemas/Polygon", fields_of::<Polygon>()),
        (
            "/components/schemas/MovingAgent",
            fields_of::<MovingAgent>(),
        ),
        (
            "/components/schemas/ObstaclesSpec",
            fields_of::<ObstaclesSpec>(),
        ),
        ("/components/schemas/Arena", fields_of::<Arena>()),
        (
            "/components/schemas/RobotParams",
            fields_of::<RobotParams>(),
        ),
        (
            "/components/schemas/RobotParams/properties/pair_footprint",
            fields_of::<Footprint>(),
        ),
        (
            "/components/schemas/ReferenceSettings",
            fields_of::<ReferenceSettings>(),
        ),
        (
            "/components/schemas/ModeLibrary",
            fields_of::<ModeLibrary>(),
        ),
        (
            "/components/schemas/ModeLibrary/properties/modes/items",
            fields_of::<Mode>(),
        ),
        (
            "/components/schemas/ModeLibrary/properties/modes/items/properties/wheels",
            fields_of::<WheelSpeeds>(),
        ),
        ("/components/schemas/PolSpec", fields_of::<PolSettings>()),
        ("/components/schemas/MilpSpec", fields_of::<MilpSettings>()),
        ("/components/schemas/DvzSpec", fields_of::<DvzSettings>()),
        (
            "/components/schemas/GreedySpec",
            fields_of::<GreedySettings>(),
        ),
        (
            "/components/schemas/Formulation/oneOf/0",
            fields_of::<EnumeratedSettings>(),
        ),
        (
            "/components/schemas/Formulation/oneOf/1",
            fields_of::<LinearisedSettings>(),
        ),
    ]
}

#[test]
fn every_request_object_of_the_document_has_exactly_the_fields_its_type_parses() {
    let doc = document();
    let mut drift = Vec::new();
    for (pointer, fields) in request_objects() {
        let documented = properties_at(&doc, pointer);
        if documented != fields {
            let only_doc: Vec<_> = documented.iter().filter(|d| !fields.contains(d)).collect();
            let only_type: Vec<_> = fields.iter().filter(|f| !documented.contains(f)).collect();
            drift.push(format!(
                "{pointer}: only in the document {only_doc:?}, only in the type {only_type:?}"
            ));
        }
    }
    assert!(
        drift.is_empty(),
        "the document and the types drifted:\n{}",
        drift.join("\n")
    );
}

#[test]
fn the_field_capture_sees_a_field_the_document_lacks() {
    // the capture itself: a struct with one field more than the document's Point
    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct PointWithZ {
        x_m: f64,
        y_m: f64,
        z_m: f64,
    }
    let doc = document();
    assert_ne!(
        properties_at(&doc, "/components/schemas/Point"),
        fields_of::<PointWithZ>()
    );
    assert_eq!(
        properties_at(&doc, "/components/schemas/Point"),
        fields_of::<Point>()
    );
}
