//! P(yes) for a yes/no question from what the model would say first. With log-probabilities:
//! the first answer token's `top_logprobs`, every spelling of yes ("Yes", " yes", "YES") summed
//! against every spelling of no, and the two compared by the paper's Bradley–Terry form
//! σ(ℓ_yes − ℓ_no), the scores ℓ being the log-probabilities of the two answers (which is the
//! same as renormalising over the two). Without them: the share of yes among k sampled answers,
//! smoothed so that k answers alike never give certainty.

/// One generated token and the most likely alternatives at its position (natural-log probabilities).
#[derive(Clone, Debug, PartialEq)]
pub struct TokenLogprobs {
    pub token: String,
    pub logprob: f64,
    pub top: Vec<(String, f64)>,
}

/// What a token or a word says: yes, no, or neither. Case, surrounding spaces, quotes and
/// punctuation do not matter.
pub fn yes_or_no(text: &str) -> Option<bool> {
    match words(text).next()?.as_str() {
        "yes" => Some(true),
        "no" => Some(false),
        _ => None,
    }
}

/// Lower-case words of a text, punctuation dropped.
fn words(text: &str) -> impl Iterator<Item = String> + '_ {
    text.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()).map(str::to_lowercase)
}

/// The Bradley–Terry probability that the option scored `a` is preferred over the one scored
/// `b`: σ(a − b) = 1 / (1 + e^(b − a)). The paper uses it with no temperature. Scores of −∞ (an
/// option never said) give 0 or 1, as the limit does; two of them give ½ (nothing to compare).
pub fn bradley_terry(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.5;
    }
    1.0 / (1.0 + (b - a).exp())
}

/// P(yes) at the first token that is not blank or punctuation, if its alternatives include a
/// yes or a no; `None` when there are no log-probabilities or the model began otherwise.
pub fn p_yes_from_logprobs(tokens: &[TokenLogprobs]) -> Option<f64> {
    let first = tokens.iter().find(|t| words(&t.token).next().is_some())?;
    let mut seen: Vec<&str> = Vec::new();
    let (mut yes, mut no) = (0.0, 0.0);
    let chosen = std::iter::once((first.token.as_str(), first.logprob));
    for (token, logprob) in first.top.iter().map(|(t, l)| (t.as_str(), *l)).chain(chosen) {
        // The chosen token is usually among the alternatives too: count each spelling once.
        if seen.contains(&token) || !logprob.is_finite() {
            continue;
        }
        seen.push(token);
        match yes_or_no(token).filter(|_| words(token).count() == 1) {
            Some(true) => yes += logprob.exp(),
            Some(false) => no += logprob.exp(),
            None => {}
        }
    }
    (yes + no > 0.0).then(|| bradley_terry(yes.ln(), no.ln()))
}

/// P(yes) from sampled answers (`None`: an answer that was neither): (yes + ½) / (answers + 1),
/// the Jeffreys estimate, so that five yeses give 0.92 and not 1. `None` when no answer counted.
pub fn p_yes_from_samples(answers: &[Option<bool>]) -> Option<f64> {
    let counted: Vec<bool> = answers.iter().flatten().copied().collect();
    if counted.is_empty() {
        return None;
    }
    let yes = counted.iter().filter(|a| **a).count() as f64;
    Some((yes + 0.5) / (counted.len() as f64 + 1.0))
}

/// The tokens of a Chat Completions choice's `logprobs`: OpenAI's `{"content": [{token,
/// logprob, top_logprobs: [{token, logprob}]}]}`, or the older completions form `{tokens,
/// token_logprobs, top_logprobs: [{token: logprob}]}` that some servers still send.
pub fn tokens_of(logprobs: &serde_json::Value) -> Option<Vec<TokenLogprobs>> {
    if let Some(content) = logprobs.get("content").and_then(|c| c.as_array()) {
        let tokens = content.iter().filter_map(|t| {
            let top = t.get("top_logprobs").and_then(|a| a.as_array()).map_or(Vec::new(), |a| {
                a.iter()
                    .filter_map(|e| Some((e.get("token")?.as_str()?.to_string(), e.get("logprob")?.as_f64()?)))
                    .collect()
            });
            Some(TokenLogprobs {
                token: t.get("token")?.as_str()?.to_string(),
                logprob: t.get("logprob")?.as_f64()?,
                top,
            })
        });
        return Some(tokens.collect());
    }
    let tokens = logprobs.get("tokens")?.as_array()?;
    let chosen = logprobs.get("token_logprobs").and_then(|a| a.as_array());
    let tops = logprobs.get("top_logprobs").and_then(|a| a.as_array());
    let position = |i: usize, token: &serde_json::Value| {
        let top = tops
            .and_then(|t| t.get(i)?.as_object())
            .map_or(Vec::new(), |m| m.iter().filter_map(|(k, v)| Some((k.clone(), v.as_f64()?))).collect());
        let logprob = chosen.and_then(|c| c.get(i)?.as_f64()).unwrap_or(f64::NEG_INFINITY);
        Some(TokenLogprobs { token: token.as_str()?.to_string(), logprob, top })
    };
    Some(tokens.iter().enumerate().filter_map(|(i, t)| position(i, t)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn at(token: &str, top: &[(&str, f64)]) -> TokenLogprobs {
        let logprob = top.iter().find(|(t, _)| *t == token).map_or(-9.0, |(_, l)| *l);
        TokenLogprobs { token: token.into(), logprob, top: top.iter().map(|(t, l)| (t.to_string(), *l)).collect() }
    }

    #[test]
    fn spellings_of_yes_and_no_are_summed_and_renormalised() {
        let l = |p: f64| p.ln();
        let tokens = [at(
            "Yes",
            &[("Yes", l(0.5)), (" yes", l(0.1)), ("YES", l(0.1)), ("No", l(0.2)), (" no", l(0.05)), ("Maybe", l(0.05))],
        )];
        let p = p_yes_from_logprobs(&tokens).unwrap();
        assert!((p - 0.7 / 0.95).abs() < 1e-12, "{p}");
    }

    #[test]
    fn bradley_terry_is_the_logistic_of_the_score_difference() {
        assert_eq!(bradley_terry(0.3, 0.3), 0.5);
        assert!((bradley_terry(1.0, 0.0) - 0.731_058_578_630_004_9).abs() < 1e-15);
        assert!((bradley_terry(0.0, 1.0) - 0.268_941_421_369_995_1).abs() < 1e-15);
        // Log-probabilities 0.6 and 0.2: three to one.
        assert!((bradley_terry(0.6f64.ln(), 0.2f64.ln()) - 0.75).abs() < 1e-12);
        assert!((bradley_terry(2.0, -1.0) + bradley_terry(-1.0, 2.0) - 1.0).abs() < 1e-15);
        assert_eq!(bradley_terry(0.0, f64::NEG_INFINITY), 1.0);
        assert_eq!(bradley_terry(f64::NEG_INFINITY, 0.0), 0.0);
        assert_eq!(bradley_terry(f64::NEG_INFINITY, f64::NEG_INFINITY), 0.5);
    }

    #[test]
    fn blank_and_punctuation_tokens_before_the_answer_are_skipped() {
        let tokens = [
            at(" ", &[(" ", -0.1)]),
            at("\"", &[("\"", -0.1)]),
            at("no", &[("no", (0.8f64).ln()), ("yes", (0.2f64).ln())]),
        ];
        assert!((p_yes_from_logprobs(&tokens).unwrap() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn an_answer_that_begins_otherwise_or_has_no_logprobs_gives_none() {
        assert_eq!(p_yes_from_logprobs(&[]), None);
        assert_eq!(p_yes_from_logprobs(&[at("The", &[("The", -0.1), ("Answer", -2.0)])]), None);
        // "yesterday" and "nope" are not answers.
        assert_eq!(p_yes_from_logprobs(&[at("yesterday", &[("yesterday", -0.1), ("nope", -1.0)])]), None);
        // The chosen token alone still counts when the alternatives were cut off.
        assert_eq!(p_yes_from_logprobs(&[at("Yes", &[])]), Some(1.0));
    }

    #[test]
    fn samples_give_a_smoothed_share() {
        assert_eq!(p_yes_from_samples(&[]), None);
        assert_eq!(p_yes_from_samples(&[None, None]), None);
        assert_eq!(p_yes_from_samples(&[Some(true); 5]), Some(5.5 / 6.0));
        assert_eq!(p_yes_from_samples(&[Some(true), Some(false), None]), Some(0.5));
        assert_eq!(yes_or_no(" **Yes**, because"), Some(true));
        assert_eq!(yes_or_no("No."), Some(false));
        assert_eq!(yes_or_no("Maybe"), None);
    }

    #[test]
    fn both_logprob_shapes_are_read() {
        let chat = json!({"content": [{"token": "Yes", "logprob": -0.1, "top_logprobs": [{"token": "Yes", "logprob": -0.1}, {"token": "No", "logprob": -2.4}]}]});
        let t = tokens_of(&chat).unwrap();
        assert_eq!(t[0].token, "Yes");
        assert_eq!(t[0].top.len(), 2);
        let old = json!({"tokens": ["No"], "token_logprobs": [-0.3], "top_logprobs": [{"No": -0.3, "Yes": -1.5}]});
        let t = tokens_of(&old).unwrap();
        assert_eq!(t[0].logprob, -0.3);
        assert!(p_yes_from_logprobs(&t).unwrap() < 0.5);
        assert_eq!(tokens_of(&json!(null)), None);
    }
}
