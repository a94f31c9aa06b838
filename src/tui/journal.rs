//! The session journal: the case, every answer and every placement the robot finished, written
//! as each is given or done (atomically, via a temporary file), so that `apricot tui --resume`
//! brings a session back after a crash or a closed terminal with the same answers and so the
//! same posterior, and never sends a placed object again. The case is stored by its
//! absolute path and its content's hash, so a resume works from any folder and a case that
//! changed since is reported instead of being replayed; a case of the bundled set, which has no
//! path, by its id (`bundled_id`; journals before it had none, and meant the set's first case).
//! A session that ends (every placement of its plan done) is marked `finished`; one that did not
//! is `unfinished`, and a new session asks before it writes over it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::series::{Series, Source};
use crate::dataset::Case;
use crate::dataset::format::{load_case, split_case_spec, to_json};
use crate::fridge::Home;
use crate::learner::Answer;
use crate::world::{Placement, Rect};

#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Journal {
    /// The case as FILE:ID with FILE absolute (journals before the hash kept it as typed), or
    /// empty for a case of the bundled set.
    pub case: String,
    /// Which case of the bundled set, by id, when `case` is empty; journals written before it
    /// have none, which means the set's first case.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bundled_id: Option<String>,
    /// The case's content hash (`fingerprint`); journals written before it have none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case_hash: Option<String>,
    pub scenario: usize,
    /// "yes", "no" or "skip", in the order given.
    pub answers: Vec<String>,
    /// The question each answer was for, so that a replay can check it is asked the same.
    #[serde(default)]
    pub questions: Vec<String>,
    /// The engine's settings (`--epsilon` and the like), so that a resume asks the same.
    #[serde(default)]
    pub engine: Vec<(String, String)>,
    /// What the robot finished, in order: a resume plans only the rest.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub placed: Vec<Placed>,
    /// The plan the robot was given and had not finished when this was written (the console
    /// quit and left it running, or died): a resume follows it instead of sending another.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub running: Option<Running>,
    /// Every placement of the session's plan is done: there is nothing to resume. Journals
    /// written before it have none, and count as unfinished when they hold anything.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub finished: bool,
}

/// One question asked, and what the operator said (`None`: skipped).
#[derive(Clone, Debug, PartialEq)]
pub struct Exchange {
    pub question: String,
    pub answer: Option<Answer>,
}

/// A plan under way at the robot: its id at the bridge, and its placements in order (the
/// robot's events number them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Running {
    pub plan: String,
    pub sent: Vec<Placed>,
}

/// One placement the robot finished: the object, its place and its left edge there (in the
/// layout's units; it stands on the place's floor).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placed {
    pub object: String,
    pub location: String,
    pub x: f64,
}

/// `placements` as the journal writes them.
pub fn placed(home: &Home, placements: &[Placement]) -> Vec<Placed> {
    placements
        .iter()
        .map(|p| Placed {
            object: home.name(p.object).into(),
            location: home.place_name(p.location).into(),
            x: p.rect.x,
        })
        .collect()
}

impl Journal {
    /// The placements the robot finished, read back; an entry that does not read is named
    /// (the journal's file, which entry, which field).
    pub fn placements(&self, path: &Path, home: &Home) -> Result<Vec<Placement>, String> {
        read_placed(&self.placed, &format!("journal {}: placed", path.display()), home)
    }

    /// The plan left running at the robot, read back (its id and placements), if any.
    pub fn running(&self, path: &Path, home: &Home) -> Result<Option<(String, Vec<Placement>)>, String> {
        let Some(r) = &self.running else { return Ok(None) };
        let sent = read_placed(&r.sent, &format!("journal {}: running.sent", path.display()), home)?;
        Ok(Some((r.plan.clone(), sent)))
    }
}

/// `placed` read back into placements; `field` names the list in errors.
pub(in crate::tui) fn read_placed(placed: &[Placed], field: &str, home: &Home) -> Result<Vec<Placement>, String> {
    placed
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let at = format!("{field}[{i}]");
            let object = home.id(&p.object).ok_or_else(|| format!("{at}.object: {}", home.unknown(&p.object)))?;
            let location = home
                .layout
                .find(&p.location)
                .ok_or_else(|| format!("{at}.location: '{}' is not a place of the fridge", p.location))?;
            let (left, _, right, _) = home.layout.extent();
            if !(left..=right).contains(&p.x) {
                return Err(format!("{at}.x: {} is outside the fridge ({left} to {right})", p.x));
            }
            let info = home.get(object);
            let rect = Rect { x: p.x, y: home.layout.place(location).floor, w: info.width, h: info.height };
            Ok(Placement { object, location, rect })
        })
        .collect()
}

/// A hash of the case's content (FNV-1a over its JSON form): it changes when the case does.
pub fn fingerprint(case: &Case, home: &Home) -> String {
    let text = to_json(std::slice::from_ref(case), home).to_string();
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    format!("fnv1a64:{hash:016x}")
}

/// `file` made absolute, so the journal can be resumed from another folder.
fn absolute(file: &str) -> String {
    let path = std::fs::canonicalize(file).or_else(|_| std::path::absolute(file)).unwrap_or_else(|_| file.into());
    path.display().to_string()
}

/// The session's case as the journal names it: FILE:ID with FILE absolute, or (empty, its id)
/// for a case of the bundled set.
fn name(series: &Series) -> (String, Option<String>) {
    let id = series.cases.get(series.index).map_or(String::new(), |c| c.id.clone());
    match &series.source {
        Source::File(file) => (format!("{}:{id}", absolute(file)), None),
        Source::Bundled => (String::new(), Some(id)),
    }
}

/// Where the console journals, and the session's fixed part: made once when it starts.
pub struct Target {
    pub path: PathBuf,
    case: String,
    bundled_id: Option<String>,
    case_hash: String,
    scenario: usize,
    engine: Vec<(String, String)>,
}

impl Target {
    /// The journal at `path` for `scenario` of the series' case (its objects named in `home`).
    pub fn new(
        path: PathBuf,
        (series, home): (&Series, &Home),
        scenario: usize,
        engine: Vec<(String, String)>,
    ) -> Target {
        let (case, bundled_id) = name(series);
        let case_hash = series.cases.get(series.index).map_or(String::new(), |c| fingerprint(c, home));
        Target { path, case, bundled_id, case_hash, scenario, engine }
    }

    /// The same file and engine settings, for a new session on `scenario` of the series' case.
    pub fn afresh(&self, (series, home): (&Series, &Home), scenario: usize) -> Target {
        Target::new(self.path.clone(), (series, home), scenario, self.engine.clone())
    }

    /// The case in words, for messages.
    fn named(&self) -> String {
        named(&self.case, self.bundled_id.as_deref())
    }

    /// Writes the answers, the robot's finished placements so far and the plan it runs now.
    pub fn write(&self, transcript: &[Exchange], placed: Vec<Placed>, running: Option<Running>) -> Result<(), String> {
        self.save(transcript, placed, running, false)
    }

    /// Writes the session as finished: every placement of its plan is done.
    pub fn write_finished(&self, transcript: &[Exchange], placed: Vec<Placed>) -> Result<(), String> {
        self.save(transcript, placed, None, true)
    }

    fn save(
        &self,
        transcript: &[Exchange],
        placed: Vec<Placed>,
        running: Option<Running>,
        finished: bool,
    ) -> Result<(), String> {
        let journal = Journal {
            case: self.case.clone(),
            bundled_id: self.bundled_id.clone(),
            case_hash: Some(self.case_hash.clone()),
            scenario: self.scenario,
            answers: transcript.iter().map(|e| e.answer.map_or("skip", |a| a.word()).to_string()).collect(),
            questions: transcript.iter().map(|e| e.question.clone()).collect(),
            engine: self.engine.clone(),
            placed,
            running,
            finished,
        };
        let text = serde_json::to_string_pretty(&journal).map_err(|e| format!("journal: {e}"))?;
        replace("journal", &self.path, &text)
    }

    /// Whether a journal can be written here, tried before the first question (with the
    /// temporary file a write uses, so an existing journal is left as it is).
    pub fn check(&self) -> Result<(), String> {
        let tmp = write_temporary("journal", &self.path, "")?;
        std::fs::remove_file(&tmp)
            .map_err(|e| format!("journal {}: cannot remove {}: {e}", self.path.display(), tmp.display()))
    }

    /// On resume: the journal's answers were given for this very case. A journal from before
    /// the hash was kept passes (its replay still stops at the first question that differs).
    pub fn same_case(&self) -> Result<(), String> {
        match parse(&self.path)?.case_hash {
            Some(hash) if hash != self.case_hash => Err(format!(
                "journal {}: case {} has changed since the session was saved (content {hash}, now {}); its answers \
                 may not fit it. Restore the file, or start a new session without --resume",
                self.path.display(),
                self.named(),
                self.case_hash
            )),
            _ => Ok(()),
        }
    }
}

/// A journal's case in words: FILE:ID, or its id in the bundled set.
fn named(case: &str, bundled_id: Option<&str>) -> String {
    match bundled_id {
        _ if !case.is_empty() => case.to_string(),
        Some(id) => format!("{id} of the bundled set"),
        None => "(the bundled one)".into(),
    }
}

/// A journal an earlier session left unfinished, which a new session would write over.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unfinished {
    pub path: PathBuf,
    /// What it holds, in words: its case, its answers and placements, a plan left running;
    /// or why it does not read.
    pub summary: String,
}

/// The journal at `path` if it holds a session that did not finish (answers given, placements
/// made or a plan left running, and not marked finished), or if it is there but does not read
/// as a journal: either way, something a new session must not write over unasked.
pub fn unfinished(path: &Path) -> Option<Unfinished> {
    if !path.exists() {
        return None;
    }
    let summary = match parse(path) {
        Err(e) => format!("it does not read as a journal ({e})"),
        Ok(j) if j.finished || (j.answers.is_empty() && j.placed.is_empty() && j.running.is_none()) => return None,
        Ok(j) => {
            let running = j.running.as_ref().map_or(String::new(), |r| format!("; plan {} left running", r.plan));
            format!(
                "case {}, scenario {}: {}, {} placed{running}",
                named(&j.case, j.bundled_id.as_deref()),
                j.scenario,
                crate::words::count(j.answers.len(), "answer"),
                j.placed.len()
            )
        }
    };
    Some(Unfinished { path: path.to_path_buf(), summary })
}

/// Replaces `path` with `text` through a temporary file beside it (its folder made if need
/// be), so that nobody ever reads half a file: the journal, and the case editor's file. `what`
/// names the file in errors.
pub(in crate::tui) fn replace(what: &str, path: &Path, text: &str) -> Result<(), String> {
    let tmp = write_temporary(what, path, text)?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{what} {}: cannot replace it: {e}", path.display()))
}

/// Writes `text` to the temporary file beside `path` (its folder made if need be); returns it.
fn write_temporary(what: &str, path: &Path, text: &str) -> Result<std::path::PathBuf, String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{what} {}: cannot make its folder {}: {e}", path.display(), dir.display()))?;
    }
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text)
        .map_err(|e| format!("{what} {}: cannot write {}: {e}", path.display(), tmp.display()))?;
    Ok(tmp)
}

/// A recorded answer with the question it was for (empty if the journal did not record it).
pub type Recorded = (String, Option<Answer>);

fn parse(path: &Path) -> Result<Journal, String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("journal {}: {e} (nothing to resume)", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("journal {}: {e}", path.display()))
}

/// The journal and its answers, once its case is known to load (an error names the journal).
pub fn read(path: &Path) -> Result<(Journal, Vec<Recorded>), String> {
    let journal = parse(path)?;
    if !journal.case.is_empty() {
        // The case is read in the world it was recorded with (`--fridge` and `--catalog`, kept
        // among the engine settings), over what its case file names.
        let setting = |key: &str| journal.engine.iter().find(|(k, v)| k == key && !v.is_empty()).map(|(_, v)| v);
        let file = Path::new(split_case_spec(&journal.case).0);
        let mut name =
            crate::dataset::format::named_world(file).map_err(|e| format!("journal {}: {e}", path.display()))?;
        if let Some(fridge) = setting("fridge") {
            name = crate::fridge::WorldName { fridge: Some(fridge.clone()), catalog: None };
        }
        if let Some(catalog) = setting("catalog") {
            name.catalog = Some(catalog.into());
        }
        let own = name.open().map_err(|e| format!("journal {}: {e}", path.display()))?;
        let home = &own;
        load_case(&journal.case, home).map_err(|e| {
            let hint = if Path::new(split_case_spec(&journal.case).0).is_absolute() {
                "was it moved or deleted? Put it back, or start a new session without --resume"
            } else {
                "this journal is older and kept the path as typed: resume from the folder the session started in"
            };
            format!("journal {}: its case {} cannot be loaded ({e}); {hint}", path.display(), journal.case)
        })?;
    }
    let answers = journal
        .answers
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let answer = match a.as_str() {
                "yes" => Some(Answer::Yes),
                "no" => Some(Answer::No),
                "skip" => None,
                other => {
                    return Err(format!(
                        "journal {}: answer {}: '{other}' is not yes, no or skip",
                        path.display(),
                        i + 1
                    ));
                }
            };
            Ok((journal.questions.get(i).cloned().unwrap_or_default(), answer))
        })
        .collect::<Result<_, _>>()?;
    Ok((journal, answers))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bundled() -> Vec<Case> {
        crate::dataset::format::parse("bundled", include_str!("../../assets/benchmark-seed1.json"), Home::paper())
            .unwrap()
    }

    #[test]
    fn a_written_journal_reads_back_with_an_absolute_case_and_a_bad_one_is_named() {
        let dir = std::env::temp_dir().join(format!("apricot-journal-{}", std::process::id()));
        let path = dir.join("j.json");
        let t = vec![
            Exchange { question: "q1".into(), answer: Some(Answer::Yes) },
            Exchange { question: "q2".into(), answer: None },
        ];
        let engine = vec![("epsilon".to_string(), "0.03".to_string())];
        let file = Source::File("assets/benchmark-seed1.json".into());
        let series = Series::new(file.clone(), bundled(), 3);
        let case = series.cases[3].clone();
        // Tests run in the crate's folder, so the relative path names the shipped file.
        let target = Target::new(path.clone(), (&series, Home::paper()), 0, engine.clone());
        target.check().unwrap();
        target.write(&t, Vec::new(), None).unwrap();
        let (j, answers) = read(&path).unwrap();
        let id = &case.id;
        assert!(
            Path::new(&j.case).is_absolute() && j.case.ends_with(&format!("benchmark-seed1.json:{id}")),
            "{}",
            j.case
        );
        assert_eq!(j.bundled_id, None);
        assert_eq!((j.case_hash, j.engine), (Some(fingerprint(&case, Home::paper())), engine));
        assert_eq!(answers, vec![("q1".to_string(), Some(Answer::Yes)), ("q2".to_string(), None)]);
        target.same_case().unwrap();
        let other = Target::new(path.clone(), (&Series::new(file, bundled(), 4), Home::paper()), 0, Vec::new());
        assert!(other.same_case().unwrap_err().contains("has changed"));
        // A journal from before the hash reads, and so does its replay.
        std::fs::write(&path, r#"{"case": "", "scenario": 0, "answers": ["no"]}"#).unwrap();
        assert_eq!(read(&path).unwrap().1, vec![(String::new(), Some(Answer::No))]);
        other.same_case().unwrap();
        std::fs::write(&path, r#"{"case": "", "scenario": 0, "answers": ["maybe"]}"#).unwrap();
        assert!(read(&path).unwrap_err().contains("'maybe'"));
        std::fs::write(&path, r#"{"case": "gone.json:3", "scenario": 0, "answers": []}"#).unwrap();
        let e = read(&path).unwrap_err();
        assert!(e.contains(&path.display().to_string()) && e.contains("gone.json:3") && e.contains("older"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_fingerprint_follows_the_content() {
        let mut cases = bundled();
        assert_eq!(fingerprint(&cases[0], Home::paper()), fingerprint(&cases[0].clone(), Home::paper()));
        assert_ne!(fingerprint(&cases[0], Home::paper()), fingerprint(&cases[1], Home::paper()));
        let before = fingerprint(&cases[0], Home::paper());
        cases[0].scenarios[0].objects_to_put_away.reverse();
        assert_ne!(fingerprint(&cases[0], Home::paper()), before);
    }

    #[test]
    fn a_case_of_the_bundled_set_is_named_by_its_id_and_an_older_journal_means_the_first() {
        let dir = std::env::temp_dir().join(format!("apricot-journal-bundled-{}", std::process::id()));
        let path = dir.join("j.json");
        let series = Series::new(Source::Bundled, bundled(), 5);
        let target = Target::new(path.clone(), (&series, Home::paper()), 0, Vec::new());
        target.write(&[], Vec::new(), None).unwrap();
        let (j, _) = read(&path).unwrap();
        assert_eq!((j.case.as_str(), j.bundled_id.as_deref()), ("", Some(series.cases[5].id.as_str())));
        target.same_case().unwrap();
        // Another case of the set, in the same file: named, and its answers are not taken.
        let first =
            Target::new(path.clone(), (&Series::new(Source::Bundled, bundled(), 0), Home::paper()), 0, Vec::new());
        let e = first.same_case().unwrap_err();
        assert!(e.contains(&format!("{} of the bundled set", series.cases[0].id)), "{e}");
        std::fs::write(&path, r#"{"case": "", "scenario": 0, "answers": []}"#).unwrap();
        assert_eq!(read(&path).unwrap().0.bundled_id, None);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_session_that_did_not_finish_is_found_and_a_finished_or_empty_one_is_not() {
        let dir = std::env::temp_dir().join(format!("apricot-journal-unfinished-{}", std::process::id()));
        let path = dir.join("j.json");
        assert_eq!(unfinished(&path), None, "no journal: nothing to keep");
        let series = Series::new(Source::Bundled, bundled(), 2);
        let target = Target::new(path.clone(), (&series, Home::paper()), 0, Vec::new());
        target.write(&[], Vec::new(), None).unwrap();
        assert_eq!(unfinished(&path), None, "a session with nothing in it");
        let t = vec![Exchange { question: "q1".into(), answer: Some(Answer::Yes) }];
        let placed = vec![Placed { object: "pepsi".into(), location: "left side of top shelf".into(), x: 0.25 }];
        let running = Some(Running { plan: "p-7".into(), sent: placed.clone() });
        target.write(&t, placed.clone(), running).unwrap();
        let found = unfinished(&path).expect("answers given and a plan left running");
        let id = &series.cases[2].id;
        assert_eq!(
            found.summary,
            format!("case {id} of the bundled set, scenario 0: 1 answer, 1 placed; plan p-7 left running")
        );
        assert_eq!(found.path, path);
        target.write_finished(&t, placed).unwrap();
        assert!(read(&path).unwrap().0.finished);
        assert_eq!(unfinished(&path), None, "every placement done: nothing to resume");
        // One from before `finished` counts as unfinished when it holds answers.
        std::fs::write(&path, r#"{"case": "", "scenario": 0, "answers": ["no"]}"#).unwrap();
        assert!(unfinished(&path).is_some());
        // One that does not read is kept too, saying why.
        std::fs::write(&path, "{ not json").unwrap();
        let found = unfinished(&path).unwrap();
        assert!(found.summary.starts_with("it does not read as a journal"), "{}", found.summary);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_journal_found_at_start_is_kept_until_the_operator_says_and_f_writes_over_it() {
        use crate::tui::app::{Action, Effect, update};
        use crate::tui::command::Command;
        use crate::tui::keys::command_for;
        use crate::tui::view::tests::{key, new_app, snapshot};
        let dir = std::env::temp_dir().join(format!("apricot-journal-found-{}", std::process::id()));
        let path = dir.join("j.json");
        std::fs::create_dir_all(&dir).unwrap();
        let earlier = r#"{"case": "", "bundled_id": "9", "scenario": 0, "answers": ["no", "yes"]}"#;
        std::fs::write(&path, earlier).unwrap();
        let mut app = new_app();
        update(&mut app, Action::JournalFound(unfinished(&path).unwrap()));
        assert!(app.log.iter().any(|l| l.contains("did not finish") && l.contains("--resume")), "{:?}", app.log);
        // The box takes only its own keys: no answer, no help.
        for c in ['y', 'n', 's', 'u', '?', 'c'] {
            assert_eq!(command_for(&app, key(c)), None, "{c}");
        }
        assert_eq!(command_for(&app, key('f')), Some(Command::StartAfresh));
        assert_eq!(command_for(&app, key('q')), Some(Command::Quit));
        let mut shown = new_app();
        let named = Unfinished { path: "journal.json".into(), ..unfinished(&path).unwrap() };
        update(&mut shown, Action::JournalFound(named));
        snapshot("journal_found", &shown);
        // Nothing writes over it meanwhile.
        let series = app.series.clone();
        let target = Target::new(path.clone(), (&series, Home::paper()), 0, Vec::new());
        let worker = crate::tui::Worker::new(
            crate::reasoner::embedded::Embedded::default().into(),
            crate::learner::LearnerConfig::default(),
            app.home,
            app.case.clone(),
            0,
            std::time::Duration::ZERO,
        );
        let mut runner = crate::tui::Runner::new(worker, Some(target));
        runner.start(vec![Effect::Journal], &app);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), earlier);
        // q quits and keeps it.
        let mut quitting = app.clone();
        update(&mut quitting, Action::Command(Command::Quit));
        assert!(quitting.quit && quitting.found.is_some());
        // f: this session writes over it.
        update(&mut app, Action::Command(Command::StartAfresh));
        assert!(app.found.is_none() && !app.quit);
        assert_eq!(command_for(&app, key('y')), Some(Command::Yes), "answers are taken (typed ahead) again");
        runner.start(vec![Effect::Journal], &app);
        assert_eq!(read(&path).unwrap().0.bundled_id.as_deref(), Some(app.case.id.as_str()));
        std::fs::remove_dir_all(&dir).ok();
    }
}
