//! Reading and writing datasets in the reference implementation's JSON format (spec §4).
//! Every problem is reported as one line naming the file, the case id and the field.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{json, Map, Value};

use super::case::{Case, Demonstration, Group, Scenario};
use crate::fridge::{Catalog, FridgeState, Item, Location};

#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("{file}: cannot read: {source}")]
    Io { file: String, source: std::io::Error },
    #[error("{file}: malformed JSON: {message}")]
    Json { file: String, message: String },
    #[error("{file}: case {case}: {field}: {message}")]
    Field { file: String, case: String, field: String, message: String },
    #[error("{file}: {message}")]
    Other { file: String, message: String },
}

/// Loads every case of a dataset file, in numeric id order.
pub fn load(path: &Path) -> Result<Vec<Case>, DatasetError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DatasetError::Io { file: file.clone(), source })?;
    parse(&file, &text)
}

/// Parses dataset text; `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<Vec<Case>, DatasetError> {
    let root: Value = serde_json::from_str(text)
        .map_err(|e| DatasetError::Json { file: file.to_string(), message: e.to_string() })?;
    let Value::Object(cases) = root else {
        return Err(DatasetError::Other { file: file.into(), message: "the top level must be an object keyed by case id".into() });
    };
    let catalog = Catalog::builtin();
    let mut out = Vec::with_capacity(cases.len());
    for (id, value) in &cases {
        let mut reader = Reader { file, case: id, catalog };
        out.push(reader.case(value)?);
    }
    out.sort_by_key(|c| (c.id.parse::<u64>().unwrap_or(u64::MAX), c.id.clone()));
    Ok(out)
}

/// Picks one case from a file given `FILE` or `FILE:ID` (the first case when no id is given).
pub fn load_case(spec: &str) -> Result<Case, DatasetError> {
    let (path, id) = split_case_spec(spec);
    let cases = load(Path::new(path))?;
    match id {
        None => cases.into_iter().next().ok_or_else(|| DatasetError::Other { file: path.into(), message: "the dataset has no cases".into() }),
        Some(id) => {
            let known = cases.len();
            cases.into_iter().find(|c| c.id == id).ok_or_else(|| DatasetError::Other {
                file: path.into(),
                message: format!("no case with id '{id}' ({known} cases in the file)"),
            })
        }
    }
}

/// `data.json:7` → (`data.json`, Some(`7`)); a path without `:ID` selects no case.
pub fn split_case_spec(spec: &str) -> (&str, Option<&str>) {
    match spec.rsplit_once(':') {
        Some((path, id)) if !id.is_empty() && !id.contains('/') => (path, Some(id)),
        _ => (spec, None),
    }
}

struct Reader<'a> {
    file: &'a str,
    case: &'a str,
    catalog: &'a Catalog,
}

impl Reader<'_> {
    fn fail(&self, field: &str, message: impl Into<String>) -> DatasetError {
        DatasetError::Field { file: self.file.into(), case: self.case.into(), field: field.into(), message: message.into() }
    }

    fn get<'v>(&self, obj: &'v Value, field: &str, path: &str) -> Result<&'v Value, DatasetError> {
        let Value::Object(map) = obj else {
            return Err(self.fail(path, "expected an object"));
        };
        map.get(field).ok_or_else(|| self.fail(&join(path, field), "missing field"))
    }

    fn case(&mut self, v: &Value) -> Result<Case, DatasetError> {
        let kind = self.string(self.get(v, "type", "")?, "type")?;
        let group = Group::parse(kind).ok_or_else(|| self.fail("type", format!("unknown case type '{kind}'")))?;
        let gt = self.string(self.get(v, "gt_preference", "")?, "gt_preference")?.to_string();
        let demos = self.array(self.get(v, "demonstrations", "")?, "demonstrations")?;
        let demonstrations = demos
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let path = format!("demonstrations[{i}]");
                Ok(Demonstration {
                    objects_to_put_away: self.names(self.get(d, "objects_to_put_away", &path)?, &join(&path, "objects_to_put_away"))?,
                    initial: self.state(self.get(d, "initial_state", &path)?, &join(&path, "initial_state"))?,
                    final_state: self.state(self.get(d, "final_state", &path)?, &join(&path, "final_state"))?,
                })
            })
            .collect::<Result<Vec<_>, DatasetError>>()?;
        let scen = self.array(self.get(v, "scenarios", "")?, "scenarios")?;
        if scen.is_empty() {
            return Err(self.fail("scenarios", "a case needs at least one scenario"));
        }
        let scenarios = scen
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let path = format!("scenarios[{i}]");
                Ok(Scenario {
                    objects_to_put_away: self.names(self.get(s, "objects_to_put_away", &path)?, &join(&path, "objects_to_put_away"))?,
                    initial: self.state(self.get(s, "initial_state", &path)?, &join(&path, "initial_state"))?,
                })
            })
            .collect::<Result<Vec<_>, DatasetError>>()?;
        Ok(Case { id: self.case.to_string(), group, gt_preference: gt, demonstrations, scenarios })
    }

    fn string<'v>(&self, v: &'v Value, path: &str) -> Result<&'v str, DatasetError> {
        v.as_str().ok_or_else(|| self.fail(path, format!("expected a string, found {}", kind_of(v))))
    }

    fn array<'v>(&self, v: &'v Value, path: &str) -> Result<&'v Vec<Value>, DatasetError> {
        v.as_array().ok_or_else(|| self.fail(path, format!("expected a list, found {}", kind_of(v))))
    }

    fn object_id(&self, v: &Value, path: &str) -> Result<crate::fridge::ObjectId, DatasetError> {
        let name = self.string(v, path)?;
        self.catalog.id(name).ok_or_else(|| self.fail(path, format!("unknown object '{name}' (not in assets/objects.tsv)")))
    }

    fn names(&self, v: &Value, path: &str) -> Result<Vec<crate::fridge::ObjectId>, DatasetError> {
        self.array(v, path)?
            .iter()
            .enumerate()
            .map(|(i, n)| self.object_id(n, &format!("{path}[{i}]")))
            .collect()
    }

    fn state(&self, v: &Value, path: &str) -> Result<FridgeState, DatasetError> {
        let Value::Object(map) = v else {
            return Err(self.fail(path, format!("expected an object keyed by location, found {}", kind_of(v))));
        };
        let mut state = FridgeState::new();
        for (loc_name, items) in map {
            let loc_path = join(path, loc_name);
            let at = Location::parse(loc_name).ok_or_else(|| self.fail(&loc_path, format!("unknown location '{loc_name}'")))?;
            for (i, item) in self.array(items, &loc_path)?.iter().enumerate() {
                let item_path = format!("{loc_path}[{i}]");
                let pair = item.as_array().filter(|a| a.len() == 2).ok_or_else(|| {
                    self.fail(&item_path, "expected [name, [x, y]]")
                })?;
                let object = self.object_id(&pair[0], &item_path)?;
                let pos = pair[1].as_array().filter(|p| p.len() == 2).ok_or_else(|| {
                    self.fail(&item_path, "expected a position [x, y]")
                })?;
                let coord = |k: usize| {
                    pos[k].as_f64().filter(|x| x.is_finite()).ok_or_else(|| self.fail(&item_path, "position coordinates must be numbers"))
                };
                state.add(at, Item { object, position: Some([coord(0)?, coord(1)?]) });
            }
        }
        Ok(state)
    }
}

fn join(path: &str, field: &str) -> String {
    if path.is_empty() { field.to_string() } else { format!("{path}.{field}") }
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

/// Writes cases in the reference format (keys are the case ids).
pub fn to_json(cases: &[Case]) -> Value {
    let catalog = Catalog::builtin();
    let mut root = Map::new();
    for case in cases {
        let demos: Vec<Value> = case
            .demonstrations
            .iter()
            .map(|d| {
                json!({
                    "objects_to_put_away": names_json(catalog, &d.objects_to_put_away),
                    "initial_state": state_json(catalog, &d.initial),
                    "final_state": state_json(catalog, &d.final_state),
                })
            })
            .collect();
        let scenarios: Vec<Value> = case
            .scenarios
            .iter()
            .map(|s| {
                json!({
                    "objects_to_put_away": names_json(catalog, &s.objects_to_put_away),
                    "initial_state": state_json(catalog, &s.initial),
                })
            })
            .collect();
        root.insert(
            case.id.clone(),
            json!({
                "type": case.group.name(),
                "gt_preference": case.gt_preference,
                "demonstrations": demos,
                "scenarios": scenarios,
            }),
        );
    }
    Value::Object(root)
}

fn names_json(catalog: &Catalog, ids: &[crate::fridge::ObjectId]) -> Value {
    Value::Array(ids.iter().map(|&id| Value::String(catalog.name(id).to_string())).collect())
}

fn state_json(catalog: &Catalog, state: &FridgeState) -> Value {
    let mut by_loc: BTreeMap<&str, Vec<Value>> = BTreeMap::new();
    for (l, it) in state.items() {
        let [x, y] = it.position.unwrap_or([0.0, l.shelf().floor()]);
        by_loc.entry(l.name()).or_default().push(json!([catalog.name(it.object), [x, y]]));
    }
    Value::Object(by_loc.into_iter().map(|(k, v)| (k.to_string(), Value::Array(v))).collect())
}
