//! Reading and writing datasets in the reference implementation's JSON format (spec §4).
//! Every problem is reported as one line naming the file, the case id and the field.
//!
//! Loading checks more than the shape: each demonstration must be possible (its final state keeps
//! every object of its initial state where it was, shows each object put away newly standing
//! somewhere, and nothing else), no two objects of a state may overlap (spec §1, judged by
//! `crate::geometry` as the world model judges it), and the ground-truth sentence must read as a
//! complete preference, so that later steps never meet a broken case.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

use super::case::{Case, Demonstration, Group, Scenario};
use crate::fridge::{FridgeState, Home, Item, Location, ObjectId, WorldName};
use crate::geometry::{Rect, collisions};

#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    // Not a `source`: the message already carries the reason, and `{:#}` would repeat it.
    #[error("{file}: cannot read: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("{file}: malformed JSON: {message}")]
    Json { file: String, message: String },
    #[error("{file}: case {case}: {field}: {message}")]
    Field { file: String, case: String, field: String, message: String },
    #[error("{file}: {message}")]
    Other { file: String, message: String },
}

/// Loads every case of a dataset file, in numeric id order, its objects named in `catalog`; a
/// file without cases is an error.
pub fn load(path: &Path, home: &Home) -> Result<Vec<Case>, DatasetError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| DatasetError::Io { file: file.clone(), error })?;
    parse(&file, &text, home)
}

/// Parses dataset text; `file` names it in errors.
pub fn parse(file: &str, text: &str, home: &Home) -> Result<Vec<Case>, DatasetError> {
    let root: Value = serde_json::from_str(text)
        .map_err(|e| DatasetError::Json { file: file.to_string(), message: e.to_string() })?;
    let Value::Object(cases) = root else {
        return Err(DatasetError::Other {
            file: file.into(),
            message: "the top level must be an object keyed by case id".into(),
        });
    };
    if cases.is_empty() {
        return Err(DatasetError::Other { file: file.into(), message: "the dataset has no cases".into() });
    }
    let mut out = Vec::with_capacity(cases.len());
    for (id, value) in &cases {
        if id.trim().is_empty() {
            return Err(DatasetError::Other { file: file.into(), message: "a case has an empty id".into() });
        }
        let mut reader = Reader { file, case: id, home };
        out.push(reader.case(value)?);
    }
    out.sort_by_key(|c| (c.id.parse::<u64>().unwrap_or(u64::MAX), c.id.clone()));
    Ok(out)
}

/// Picks one case from a file given `FILE` or `FILE:ID` (the first case when no id is given).
/// A spec that names an existing file as a whole is that file, even if its name holds a `:`.
pub fn load_case(spec: &str, home: &Home) -> Result<Case, DatasetError> {
    let mut picked = load_case_in(spec, home)?;
    Ok(picked.cases.swap_remove(picked.index))
}

/// A case picked from its file, with the whole file: what a series of cases starts from.
pub struct Picked<'a> {
    /// The file part of the spec.
    pub file: &'a str,
    pub cases: Vec<Case>,
    /// Where the picked case is in `cases`.
    pub index: usize,
}

/// `load_case`, keeping the file's other cases (one read of the file).
pub fn load_case_in<'a>(spec: &'a str, home: &Home) -> Result<Picked<'a>, DatasetError> {
    let (file, id) = case_spec(spec)?;
    let cases = load(Path::new(file), home)?;
    let index = match id {
        None if cases.is_empty() => {
            return Err(DatasetError::Other { file: file.into(), message: "the dataset has no cases".into() });
        }
        None => 0,
        Some(id) => cases.iter().position(|c| c.id == id).ok_or_else(|| {
            let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
            let listed = match ids.as_slice() {
                few if few.len() <= 10 => format!("cases in the file: {}", few.join(", ")),
                many => format!(
                    "{} in the file, {} to {}",
                    crate::words::count(many.len(), "case"),
                    many[0],
                    many[many.len() - 1]
                ),
            };
            DatasetError::Other { file: file.into(), message: format!("no case with id '{id}' ({listed})") }
        })?,
    };
    Ok(Picked { file, cases, index })
}

/// The world a case file names (its cases' `fridge` and `catalog` fields, which must agree),
/// with paths made whole from the file's folder; the default when it names none. A file that
/// cannot be read or parsed names none here: loading it reports what is wrong.
pub fn named_world(path: &Path) -> Result<WorldName, DatasetError> {
    let file = path.display().to_string();
    let Some(Value::Object(cases)) = std::fs::read_to_string(path).ok().and_then(|t| serde_json::from_str(&t).ok())
    else {
        return Ok(WorldName::default());
    };
    let mut named: Option<(String, WorldName)> = None;
    for (id, case) in &cases {
        let field = |key: &str| case.get(key).and_then(Value::as_str).map(str::to_string);
        let name = WorldName { fridge: field("fridge"), catalog: field("catalog").map(PathBuf::from) };
        match &named {
            None => named = Some((id.clone(), name)),
            Some((first, n)) if *n != name => {
                return Err(DatasetError::Other {
                    file,
                    message: format!(
                        "case {id} names another fridge or catalog than case {first}: the cases of one file share one world"
                    ),
                });
            }
            Some(_) => {}
        }
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok(named.map(|(_, n)| n.relative_to(dir)).unwrap_or_default())
}

/// Writes into every case of `json` (as [`to_json`] makes it) the world `home` is named by, as a
/// file in `dir` names it; nothing for the paper's fridge and catalog.
pub fn name_world(json: &mut Value, home: &Home, dir: &Path) {
    let name = home.name.written_from(dir);
    let Value::Object(cases) = json else { return };
    for case in cases.values_mut().filter_map(Value::as_object_mut) {
        if let Some(fridge) = &name.fridge {
            case.insert("fridge".into(), json!(fridge));
        }
        if let Some(catalog) = &name.catalog {
            case.insert("catalog".into(), json!(catalog.display().to_string()));
        }
    }
}

/// A `--case FILE[:ID]` spec as every command reads it: its file and case id (`None`: the file
/// names no case). A spec that names an existing file as a whole is that file, even if its name
/// holds a `:`; one that ends in `:` names no case and is refused, naming the file.
pub fn case_spec(spec: &str) -> Result<(&str, Option<&str>), DatasetError> {
    if let Some(file) = spec.strip_suffix(':').filter(|_| !Path::new(spec).is_file()) {
        return Err(DatasetError::Other {
            file: file.into(),
            message: "no case id after ':' (use FILE or FILE:ID)".into(),
        });
    }
    Ok(if Path::new(spec).is_file() { (spec, None) } else { split_case_spec(spec) })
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
    home: &'a Home,
}

impl Reader<'_> {
    fn fail(&self, field: &str, message: impl Into<String>) -> DatasetError {
        DatasetError::Field {
            file: self.file.into(),
            case: self.case.into(),
            field: field.into(),
            message: message.into(),
        }
    }

    fn get<'v>(&self, obj: &'v Value, field: &str, path: &str) -> Result<&'v Value, DatasetError> {
        let Value::Object(map) = obj else {
            return Err(self.fail(path, format!("expected an object, found {}", kind_of(obj))));
        };
        map.get(field).ok_or_else(|| self.fail(&join(path, field), "missing field"))
    }

    fn case(&mut self, v: &Value) -> Result<Case, DatasetError> {
        if !v.is_object() {
            return Err(DatasetError::Other {
                file: self.file.into(),
                message: format!(
                    "case {}: expected an object with demonstrations and scenarios (and optionally type, group and gt_preference), found {}",
                    self.case,
                    kind_of(v)
                ),
            });
        }
        // `type` only labels a case for reports (the learner never reads it), so a value the spec
        // does not name (another generator's group) is kept as the label instead of refused.
        let type_name = self.optional_string(v, "type")?;
        let kind = type_name.and_then(Group::parse);
        let label = match self.optional_string(v, "group")? {
            Some(group) => Some(group.to_string()),
            None => type_name.filter(|_| kind.is_none()).map(|t| t.trim().to_string()),
        };
        let gt = self.optional_string(v, "gt_preference")?.map(str::to_string);
        if let Some(gt) = &gt {
            self.ground_truth(gt)?;
        }
        let demos = self.array(self.get(v, "demonstrations", "")?, "demonstrations")?;
        if demos.is_empty() {
            return Err(self.fail("demonstrations", "a case needs at least one demonstration"));
        }
        let demonstrations = demos
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let path = format!("demonstrations[{i}]");
                Ok(Demonstration {
                    objects_to_put_away: self
                        .names(self.get(d, "objects_to_put_away", &path)?, &join(&path, "objects_to_put_away"))?,
                    initial: self.state(self.get(d, "initial_state", &path)?, &join(&path, "initial_state"))?,
                    final_state: self.state(self.get(d, "final_state", &path)?, &join(&path, "final_state"))?,
                })
            })
            .collect::<Result<Vec<_>, DatasetError>>()?;
        for (i, d) in demonstrations.iter().enumerate() {
            self.check_demonstration(&format!("demonstrations[{i}]"), d)?;
        }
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
                    objects_to_put_away: self
                        .names(self.get(s, "objects_to_put_away", &path)?, &join(&path, "objects_to_put_away"))?,
                    initial: self.state(self.get(s, "initial_state", &path)?, &join(&path, "initial_state"))?,
                })
            })
            .collect::<Result<Vec<_>, DatasetError>>()?;
        Ok(Case { id: self.case.to_string(), kind, label, gt_preference: gt, demonstrations, scenarios })
    }

    /// The sentence must read as a preference that gives every category a rule (spec §3).
    fn ground_truth(&self, sentence: &str) -> Result<(), DatasetError> {
        let home = self.home;
        let truth =
            crate::preference::text::parse(home, sentence).map_err(|e| self.fail("gt_preference", e.to_string()))?;
        let missing: Vec<&str> =
            home.categories().filter(|&c| truth.rule(c).is_none()).map(|c| home.category_name(c)).collect();
        if !missing.is_empty() {
            return Err(self.fail(
                "gt_preference",
                format!("gives no rule for {} (every category needs one)", missing.join(", ")),
            ));
        }
        Ok(())
    }

    /// A demonstration must be possible to replay: the final state keeps every object of the
    /// initial state where it stood, shows each object put away newly standing somewhere, and
    /// shows nothing else.
    fn check_demonstration(&self, path: &str, d: &Demonstration) -> Result<(), DatasetError> {
        use crate::fridge::Region;
        let field = join(path, "final_state");
        let name = |o: ObjectId| self.home.name(o);
        // What the final state shows beyond the initial state, per half-shelf.
        let mut added: Vec<(Location, ObjectId)> = Vec::new();
        for l in self.home.places() {
            let mut left: Vec<ObjectId> = d.final_state.at(l).iter().map(|it| it.object).collect();
            for it in d.initial.at(l) {
                let Some(k) = left.iter().position(|&o| o == it.object) else {
                    return Err(self.fail(
                        &field,
                        format!(
                            "'{}' was on the {} in the initial state but the final state does not show it there",
                            name(it.object),
                            self.home.place_name(l)
                        ),
                    ));
                };
                left.remove(k);
            }
            added.extend(left.into_iter().map(|o| (l, o)));
        }
        let plan = d.as_plan(self.home).map_err(|m| self.fail(&field, m))?;
        for a in &plan.actions {
            let Region::Specific(l) = a.region else { continue };
            if let Some(k) = added.iter().position(|&p| p == (l, a.object)) {
                added.remove(k);
            }
        }
        if let Some(&(l, o)) = added.first() {
            return Err(self.fail(
                &field,
                format!(
                    "'{}' on the {} is neither in the initial state nor among objects_to_put_away",
                    name(o),
                    self.home.place_name(l)
                ),
            ));
        }
        Ok(())
    }

    /// A string field that may be left out (or given as null).
    fn optional_string<'v>(&self, obj: &'v Value, field: &str) -> Result<Option<&'v str>, DatasetError> {
        match obj.get(field) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => self.string(v, field).map(Some),
        }
    }

    fn string<'v>(&self, v: &'v Value, path: &str) -> Result<&'v str, DatasetError> {
        v.as_str().ok_or_else(|| self.fail(path, format!("expected a string, found {}", kind_of(v))))
    }

    fn array<'v>(&self, v: &'v Value, path: &str) -> Result<&'v Vec<Value>, DatasetError> {
        v.as_array().ok_or_else(|| self.fail(path, format!("expected a list, found {}", kind_of(v))))
    }

    fn object_id(&self, v: &Value, path: &str) -> Result<ObjectId, DatasetError> {
        let name = self.string(v, path)?;
        self.home.id(name).ok_or_else(|| self.fail(path, self.home.unknown(name)))
    }

    fn names(&self, v: &Value, path: &str) -> Result<Vec<ObjectId>, DatasetError> {
        self.array(v, path)?.iter().enumerate().map(|(i, n)| self.object_id(n, &format!("{path}[{i}]"))).collect()
    }

    fn state(&self, v: &Value, path: &str) -> Result<FridgeState, DatasetError> {
        let Value::Object(map) = v else {
            return Err(self.fail(path, format!("expected an object keyed by location, found {}", kind_of(v))));
        };
        let mut state = FridgeState::new();
        let mut standing = Vec::new();
        for (loc_name, items) in map {
            let loc_path = join(path, loc_name);
            let at = self
                .home
                .layout
                .find(loc_name)
                .ok_or_else(|| self.fail(&loc_path, format!("unknown location '{loc_name}'")))?;
            for (i, item) in self.array(items, &loc_path)?.iter().enumerate() {
                let item_path = format!("{loc_path}[{i}]");
                let pair = item
                    .as_array()
                    .filter(|a| a.len() == 2)
                    .ok_or_else(|| self.fail(&item_path, "expected [name, [x, y]]"))?;
                let object = self.object_id(&pair[0], &item_path)?;
                let pos = pair[1]
                    .as_array()
                    .filter(|p| p.len() == 2)
                    .ok_or_else(|| self.fail(&item_path, "expected a position [x, y]"))?;
                let coord = |k: usize| {
                    pos[k].as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                        self.fail(
                            &item_path,
                            format!("position coordinates must be numbers, found {}", kind_of(&pos[k])),
                        )
                    })
                };
                let (x, y) = (coord(0)?, coord(1)?);
                let (left, _, right, _) = self.home.layout.extent();
                if !(left..=right).contains(&x) {
                    return Err(self.fail(&item_path, format!("x = {x} is outside the fridge ({left} to {right})")));
                }
                let place = self.home.layout.place(at);
                let floor = place.floor;
                if (y - floor).abs() > 1e-6 {
                    let name = &place.name;
                    return Err(self.fail(&item_path, format!("y = {y} is not the floor of the {name} ({floor})")));
                }
                state.add(at, Item { object, position: Some([x, y]) });
                standing.push((at, object, [x, y]));
            }
        }
        self.check_overlaps(path, &standing)?;
        Ok(state)
    }

    /// No two objects standing in a state overlap (touching is fine, and so is sticking out past
    /// the half-shelf's edge: spec §1).
    fn check_overlaps(&self, path: &str, standing: &[(Location, ObjectId, [f64; 2])]) -> Result<(), DatasetError> {
        let rects: Vec<Rect> = standing
            .iter()
            .map(|&(at, object, [x, _])| {
                let info = self.home.get(object);
                Rect { x, y: self.home.layout.place(at).floor, w: info.width, h: info.height }
            })
            .collect();
        let Some((i, j)) = collisions(&rects).next() else { return Ok(()) };
        let describe = |(at, object, [x, y]): (Location, ObjectId, [f64; 2])| {
            format!("'{}' at [{x}, {y}] on the {}", self.home.name(object), self.home.place_name(at))
        };
        Err(self.fail(path, format!("{} and {} overlap", describe(standing[i]), describe(standing[j]))))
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

/// Writes cases in the reference format (keys are the case ids), naming objects as `catalog` does.
pub fn to_json(cases: &[Case], home: &Home) -> Value {
    let mut root = Map::new();
    for case in cases {
        let demos: Vec<Value> = case
            .demonstrations
            .iter()
            .map(|d| {
                json!({
                    "objects_to_put_away": names_json(home, &d.objects_to_put_away),
                    "initial_state": state_json(home, &d.initial),
                    "final_state": state_json(home, &d.final_state),
                })
            })
            .collect();
        let scenarios: Vec<Value> = case
            .scenarios
            .iter()
            .map(|s| {
                json!({
                    "objects_to_put_away": names_json(home, &s.objects_to_put_away),
                    "initial_state": state_json(home, &s.initial),
                })
            })
            .collect();
        let mut entry = Map::new();
        if let Some(kind) = case.kind {
            entry.insert("type".into(), json!(kind.name()));
        }
        if let Some(label) = &case.label {
            entry.insert("group".into(), json!(label));
        }
        if let Some(gt) = &case.gt_preference {
            entry.insert("gt_preference".into(), json!(gt));
        }
        entry.insert("demonstrations".into(), json!(demos));
        entry.insert("scenarios".into(), json!(scenarios));
        root.insert(case.id.clone(), Value::Object(entry));
    }
    Value::Object(root)
}

fn names_json(home: &Home, ids: &[ObjectId]) -> Value {
    Value::Array(ids.iter().map(|&id| Value::String(home.name(id).to_string())).collect())
}

fn state_json(home: &Home, state: &FridgeState) -> Value {
    let mut by_loc: BTreeMap<&str, Vec<Value>> = BTreeMap::new();
    for (l, it) in state.items() {
        let place = home.layout.place(l);
        let [x, y] = it.position.unwrap_or([place.left, place.floor]);
        by_loc.entry(place.name.as_str()).or_default().push(json!([home.name(it.object), [x, y]]));
    }
    Value::Object(by_loc.into_iter().map(|(k, v)| (k.to_string(), Value::Array(v))).collect())
}
