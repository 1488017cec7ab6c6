//! Feature expressions of a scene file: a number or a linear expression in the task features
//! (`"x"`, `"a/2"`, `"2*c/3 + 1"`, `"-10"`), parsed once when the file is read (a syntax error is
//! a RON error at the string's line and column) and evaluated by feature name.

use serde::{Deserialize, Deserializer};

use crate::task::error::TaskError;

/// A number or a linear expression in the task features, parsed at load.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A constant.
    Num(f64),
    /// A linear expression over feature names.
    Linear(LinExpr),
}

/// A 3-vector of expressions.
pub type Expr3 = (Expr, Expr, Expr);

/// A parsed linear expression: `constant + Σ coef · feature`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinExpr {
    /// The text it was parsed from (for messages).
    pub source: String,
    /// The constant.
    pub constant: f64,
    /// `(feature name, coefficient)`, at most one term per occurrence.
    pub terms: Vec<(String, f64)>,
}

impl LinExpr {
    /// Parses `s`: sums and differences of products/quotients of numbers and names; each term
    /// may hold at most one name, which must not be a divisor. Names are checked against the
    /// task features by [`LinExpr::check_names`].
    pub fn parse(s: &str) -> Result<LinExpr, String> {
        let mut out = LinExpr {
            source: s.to_string(),
            constant: 0.0,
            terms: Vec::new(),
        };
        for (sign, term) in signed_terms(s)? {
            let mut coef = sign;
            let mut name: Option<String> = None;
            let mut op = '*';
            let mut tok = String::new();
            let mut flush = |tok: &str, op: char| -> Result<(), String> {
                if tok.is_empty() {
                    return Err(format!("malformed expression {s:?}"));
                }
                if let Ok(v) = tok.parse::<f64>() {
                    if op == '*' {
                        coef *= v;
                    } else {
                        if v == 0.0 {
                            return Err(format!("division by zero in {s:?}"));
                        }
                        coef /= v;
                    }
                    return Ok(());
                }
                if op == '/' || name.is_some() {
                    return Err(format!("expression {s:?} is not linear in the features"));
                }
                name = Some(tok.to_string());
                Ok(())
            };
            for ch in term.chars() {
                if ch == '*' || ch == '/' {
                    flush(&tok, op)?;
                    tok.clear();
                    op = ch;
                } else {
                    tok.push(ch);
                }
            }
            flush(&tok, op)?;
            match name {
                Some(n) => out.terms.push((n, coef)),
                None => out.constant += coef,
            }
        }
        Ok(out)
    }

    /// Checks that every name is one of `features`.
    pub fn check_names(&self, features: &[&str]) -> Result<(), String> {
        match self
            .terms
            .iter()
            .find(|(n, _)| !features.contains(&n.as_str()))
        {
            None => Ok(()),
            Some((n, _)) => Err(format!(
                "unknown name {n:?} in expression {:?} (task features: {})",
                self.source,
                features.join(", ")
            )),
        }
    }

    /// The value for the feature values `values` (names `names`).
    pub fn eval(&self, names: &[&str], values: &[f64]) -> Result<f64, TaskError> {
        let mut v = self.constant;
        for (n, c) in &self.terms {
            let i = names
                .iter()
                .position(|f| f == n)
                .ok_or_else(|| TaskError::Invalid(self.check_names(names).unwrap_err()))?;
            v += c * values[i];
        }
        Ok(v)
    }
}

// `s` without whitespace split into signed terms; a sign right after the `e` of a number's
// exponent belongs to the number.
fn signed_terms(s: &str) -> Result<Vec<(f64, String)>, String> {
    let cleaned: String = s.chars().filter(|c| !c.is_whitespace()).collect();
    if cleaned.is_empty() {
        return Err(format!("empty expression {s:?}"));
    }
    let mut terms: Vec<(f64, String)> = Vec::new();
    let mut cur = String::new();
    let mut sign = 1.0;
    let mut leading_sign = false;
    for ch in cleaned.chars() {
        let last_tok = cur.rsplit(['*', '/']).next().unwrap_or("");
        let exponent = last_tok.len() > 1
            && last_tok.ends_with(['e', 'E'])
            && last_tok[..last_tok.len() - 1].parse::<f64>().is_ok();
        if (ch == '+' || ch == '-') && !exponent {
            if cur.is_empty() {
                if !terms.is_empty() || leading_sign {
                    return Err(format!("malformed expression {s:?}"));
                }
                leading_sign = true;
            } else {
                terms.push((sign, std::mem::take(&mut cur)));
            }
            sign = if ch == '-' { -1.0 } else { 1.0 };
            continue;
        }
        cur.push(ch);
    }
    if cur.is_empty() {
        return Err(format!("expression {s:?} ends with an operator"));
    }
    terms.push((sign, cur));
    Ok(terms)
}

impl<'de> Deserialize<'de> for Expr {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Expr, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Num(f64),
            Text(String),
        }
        match Raw::deserialize(d)? {
            Raw::Num(v) => Ok(Expr::Num(v)),
            Raw::Text(s) => LinExpr::parse(&s)
                .map(Expr::Linear)
                .map_err(serde::de::Error::custom),
        }
    }
}

impl Expr {
    /// The value for the feature values `values` (names `names`).
    pub fn eval(&self, names: &[&str], values: &[f64]) -> Result<f64, TaskError> {
        match self {
            Expr::Num(v) => Ok(*v),
            Expr::Linear(e) => e.eval(names, values),
        }
    }
}

/// Evaluates a 3-vector of expressions.
pub(crate) fn eval3(e: &Expr3, names: &[&str], values: &[f64]) -> Result<[f64; 3], TaskError> {
    Ok([
        e.0.eval(names, values)?,
        e.1.eval(names, values)?,
        e.2.eval(names, values)?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_expressions() {
        let f = ["a", "b", "c"];
        let v = [6.0, 1.0, 3.0];
        let ev = |s: &str| LinExpr::parse(s).unwrap().eval(&f, &v).unwrap();
        assert_eq!(ev("a/2"), 3.0);
        assert_eq!(ev("2*c/3"), 2.0);
        assert_eq!(ev("-10"), -10.0);
        assert_eq!(ev("a - 2*b + 1"), 5.0);
        assert_eq!(ev("-a"), -6.0);
        assert_eq!(ev("1e-1*a"), 0.6000000000000001);
        assert!(LinExpr::parse("a*b").is_err());
        assert!(LinExpr::parse("1/a").is_err());
        assert!(
            LinExpr::parse("d")
                .unwrap()
                .check_names(&f)
                .unwrap_err()
                .contains("unknown name")
        );
        assert!(LinExpr::parse("a+").is_err());
    }

    #[test]
    fn an_expression_is_parsed_once_when_read() {
        let e: Expr3 = ron::from_str(r#"("a/2", 1.5, "-b")"#).unwrap();
        assert!(matches!(&e.0, Expr::Linear(l) if l.terms == vec![("a".to_string(), 0.5)]));
        assert_eq!(
            eval3(&e, &["a", "b"], &[4.0, 2.0]).unwrap(),
            [2.0, 1.5, -2.0]
        );
        let bad = ron::from_str::<Expr3>("(\"a*b\", 0, 0)").unwrap_err();
        assert!(bad.code.to_string().contains("not linear"), "{bad}");
    }
}
