//! A content-addressed cache of model answers on disk, so that a rerun of the same work asks the
//! server nothing. The key is the SHA-256 of the request body in canonical form (model, messages
//! and every parameter sent, object keys sorted) together with its *scope*: the server (scheme,
//! host and port) and the model the server says it serves, so that two servers, or two models
//! behind one URL under the name `default`, never answer for each other. The body never holds
//! the API key (that travels in a header), so neither does the cache. Writes go to a temporary
//! file that is renamed into place: a reader sees a whole entry or none, and a broken entry
//! counts as a miss.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde_json::Value;
use sha2::{Digest, Sha256};

#[derive(Clone, Debug)]
pub struct Cache {
    dir: PathBuf,
}

/// Bumped when the entry format changes, so that old entries are misses, not errors.
const FORMAT: u64 = 2;

impl Cache {
    pub fn new(dir: impl Into<PathBuf>) -> Cache {
        Cache { dir: dir.into() }
    }

    /// `$XDG_CACHE_HOME/apricot/llm`, else `~/.cache/apricot/llm`.
    pub fn default_dir() -> Option<PathBuf> {
        super::config::default_cache_dir()
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The key of a request body sent within `scope` (`{"server": ..., "served": ...}`).
    pub fn key(scope: &Value, body: &Value) -> String {
        let mut text = String::new();
        canonical(&serde_json::json!({ "scope": scope, "request": body }), &mut text);
        let digest = Sha256::digest(text.as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    fn path(&self, key: &str) -> PathBuf {
        self.dir.join(&key[..2]).join(format!("{key}.json"))
    }

    /// The stored answer to `body`, if there is a whole entry for exactly this request and scope.
    pub fn get(&self, scope: &Value, body: &Value) -> Option<Value> {
        let text = std::fs::read_to_string(self.path(&Cache::key(scope, body))).ok()?;
        let mut entry: Value = serde_json::from_str(&text).ok()?;
        let matches = entry.get("format") == Some(&Value::from(FORMAT))
            && entry.get("scope") == Some(scope)
            && entry.get("request") == Some(body);
        matches.then(|| entry.get_mut("response").map(Value::take)).flatten()
    }

    /// Stores the answer to `body` within `scope`, replacing any entry for it.
    pub fn put(&self, scope: &Value, body: &Value, response: &Value) -> std::io::Result<()> {
        static SERIAL: AtomicU64 = AtomicU64::new(0);
        let key = Cache::key(scope, body);
        let path = self.path(&key);
        let folder = path.parent().expect("an entry has a folder");
        std::fs::create_dir_all(folder)?;
        let entry = serde_json::json!({ "format": FORMAT, "scope": scope, "request": body, "response": response });
        let serial = SERIAL.fetch_add(1, Ordering::Relaxed);
        let temp = folder.join(format!(".{key}.{}.{serial}.tmp", std::process::id()));
        let written = (|| {
            let mut file = std::fs::File::create(&temp)?;
            file.write_all(serde_json::to_string_pretty(&entry)?.as_bytes())?;
            file.sync_all()?;
            std::fs::rename(&temp, &path)
        })();
        if written.is_err() {
            let _ = std::fs::remove_file(&temp);
        }
        written
    }
}

/// JSON with object keys in sorted order, whatever order the map keeps them in.
fn canonical(v: &Value, out: &mut String) {
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(k.clone()).to_string());
                out.push(':');
                canonical(&map[k], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical(item, out);
            }
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("apricot-cache-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn scope(server: &str) -> Value {
        json!({"server": server, "served": null})
    }

    #[test]
    fn the_key_depends_on_content_and_scope_not_on_key_order() {
        let here = scope("http://127.0.0.1:8080");
        let a = json!({"model": "m", "messages": [{"role": "user", "content": "hi"}], "temperature": 0.7});
        let b = json!({"temperature": 0.7, "messages": [{"content": "hi", "role": "user"}], "model": "m"});
        assert_eq!(Cache::key(&here, &a), Cache::key(&here, &b));
        let c = json!({"model": "m", "messages": [{"role": "user", "content": "hi"}], "temperature": 0.2});
        assert_ne!(Cache::key(&here, &a), Cache::key(&here, &c));
        assert_ne!(Cache::key(&here, &a), Cache::key(&scope("http://127.0.0.1:8081"), &a));
        let served = json!({"server": "http://127.0.0.1:8080", "served": "smollm2"});
        assert_ne!(Cache::key(&here, &a), Cache::key(&served, &a));
        assert_eq!(Cache::key(&here, &a).len(), 64);
    }

    #[test]
    fn entries_read_back_and_broken_ones_are_misses() {
        let cache = Cache::new(temp_dir("roundtrip"));
        let here = scope("http://x:1");
        let body = json!({"model": "m", "messages": []});
        assert_eq!(cache.get(&here, &body), None);
        cache.put(&here, &body, &json!({"choices": [1]})).unwrap();
        assert_eq!(cache.get(&here, &body), Some(json!({"choices": [1]})));
        assert_eq!(cache.get(&scope("http://y:1"), &body), None, "another server's answer");
        let path = cache.path(&Cache::key(&here, &body));
        std::fs::write(&path, "{\"format\": 2, \"request\": ").unwrap();
        assert_eq!(cache.get(&here, &body), None);
        cache.put(&here, &body, &json!({"choices": [2]})).unwrap();
        assert_eq!(cache.get(&here, &body), Some(json!({"choices": [2]})));
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(cache.dir()).unwrap();
    }
}
