//! Which column is the chainage, which the contact-wire height, and which are side channels: from the
//! header's names (see [`super::names`]) together with what the first rows hold. A height column must have
//! a height's values (metres above the rail, a few of them); when no column is clearly the height, or two
//! are, the import stops and asks ([`ImportError::AmbiguousHeight`]) rather than guess.

use serde::{Deserialize, Serialize};

use super::chainage::km_plus_m;
use super::channels::{channel_scale, ChannelRole, ChannelSpec};
use super::detect::{is_missing, parse_number};
use super::error::ImportError;
use super::median::median;
use super::names::{ColumnName, NamedUnit, Role};
use super::settings::{ColumnRef, LengthUnit};

/// What the sample rows hold in one column.
#[derive(Debug, Clone, Default)]
pub(crate) struct Evidence {
    /// The numbers read (km+m chainage in m), in row order.
    pub numbers: Vec<f64>,
    /// Fields written as km+m.
    pub km_plus_m: usize,
    /// Fields that are neither numbers nor missing-value marks.
    pub words: usize,
}

impl Evidence {
    /// Mostly numbers: at least two, and more than words.
    pub fn numeric(&self) -> bool {
        self.numbers.len() >= 2 && self.numbers.len() > self.words
    }

    /// Strictly one way over the sample (a chainage or a counter).
    fn monotonic(&self) -> bool {
        let steps = self.numbers.windows(2).map(|w| w[1] - w[0]);
        let (up, down) = steps.fold((0, 0), |(u, d), s| (u + usize::from(s > 0.0), d + usize::from(s < 0.0)));
        self.numbers.len() >= 2 && (up == 0 || down == 0) && up + down == self.numbers.len() - 1
    }

    fn median(&self) -> f64 {
        median(&self.numbers)
    }
}

/// What each column of the sample rows holds.
pub(crate) fn evidence(rows: &[Vec<String>], columns: usize, decimal_comma: bool) -> Vec<Evidence> {
    let mut out = vec![Evidence::default(); columns];
    for row in rows {
        for (e, field) in out.iter_mut().zip(row) {
            if let Some(v) = parse_number(field, decimal_comma).filter(|v| v.is_finite()) {
                e.numbers.push(v);
            } else if let Some(v) = km_plus_m(field) {
                e.numbers.push(v);
                e.km_plus_m += 1;
            } else if !is_missing(field) {
                e.words += 1;
            }
        }
    }
    out
}

/// The heights of a contact wire above rail, m, that a height column's median must lie in to be taken as
/// one when choosing among columns (wires hang at 4.8-6.5 m; a margin either side).
const CHOOSE_HEIGHT_M: (f64, f64) = (3.5, 7.5);
/// The range outside which a column taken as a height is refused outright.
pub(crate) const REFUSE_HEIGHT_M: (f64, f64) = (3.0, 8.0);
/// A ready irregularity's median beyond this is impossible (overlaps lift a wire by about 0.5 m), m.
pub(crate) const REFUSE_IRREGULARITY_M: f64 = 1.0;

/// The unit in which a median value is a plausible wire height: the header's unit, else mm or m.
fn height_unit_for(median: f64, unit: Option<NamedUnit>) -> Option<LengthUnit> {
    let inside = |m: f64| (CHOOSE_HEIGHT_M.0..=CHOOSE_HEIGHT_M.1).contains(&m);
    match unit {
        Some(NamedUnit::Length(u)) => inside(median * u.to_m()).then_some(u),
        Some(NamedUnit::Cm) => None,
        Some(_) => None,
        None => [LengthUnit::Mm, LengthUnit::M].into_iter().find(|u| inside(median * u.to_m())),
    }
}

/// A length unit (or none written): the column can hold heights.
fn length_or_none(unit: Option<NamedUnit>) -> bool {
    unit.is_none_or(|u| u.metres().is_some() && u != NamedUnit::KmPlusM)
}

/// A candidate column as a user deciding between them needs to see it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnSummary {
    /// 1-based.
    pub column: usize,
    pub name: String,
    pub unit: Option<String>,
    /// Over the rows read for the question, in file units (NaN, `null` in JSON, without values).
    #[serde(with = "super::missing::value")]
    pub min: f64,
    #[serde(with = "super::missing::value")]
    pub max: f64,
    #[serde(with = "super::missing::value")]
    pub median: f64,
    pub values: usize,
    /// Up to [`SPARKLINE`] values evenly taken from those rows, for a small plot.
    pub sparkline: Vec<f64>,
}

pub const SPARKLINE: usize = 80;

/// The question an undecided import asks: which of these columns is the contact-wire height?
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnQuestion {
    pub file: String,
    /// Why the import could not decide.
    pub reason: String,
    pub candidates: Vec<ColumnSummary>,
}

impl ImportError {
    /// The question to ask, when the import stopped because it could not tell the height column.
    pub fn question(&self) -> Option<ColumnQuestion> {
        match self {
            ImportError::AmbiguousHeight { file, reason, candidates } => {
                Some(ColumnQuestion { file: file.clone(), reason: reason.clone(), candidates: candidates.clone() })
            }
            _ => None,
        }
    }
}

/// Summaries of `candidates` (0-based columns) over `rows`.
pub(crate) fn summaries(
    candidates: &[usize],
    names: Option<&[ColumnName]>,
    rows: &[Vec<String>],
    decimal_comma: bool,
) -> Vec<ColumnSummary> {
    candidates
        .iter()
        .map(|&c| {
            let values: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.get(c))
                .filter_map(|f| parse_number(f, decimal_comma).filter(|v| v.is_finite()))
                .collect();
            let (min, max) = match values.is_empty() {
                true => (f64::NAN, f64::NAN),
                false => values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v))),
            };
            let step = values.len().div_ceil(SPARKLINE).max(1);
            let name = names.and_then(|n| n.get(c));
            ColumnSummary {
                column: c + 1,
                name: name.map_or(format!("column {}", c + 1), |n| n.raw.clone()),
                unit: name.and_then(|n| n.unit_text.clone()),
                min,
                max,
                median: if values.is_empty() { f64::NAN } else { median(&values) },
                values: values.len(),
                sparkline: values.iter().step_by(step).copied().collect(),
            }
        })
        .collect()
}

/// The columns chosen, with how.
#[derive(Debug, Clone)]
pub(crate) struct Choice {
    pub chainage: usize,
    pub chainage_km_plus_m: bool,
    pub height: usize,
    /// Why the height column was taken (for notes and errors).
    pub height_because: String,
    pub chainage_because: String,
    pub channels: Vec<ChannelSpec>,
}

/// Resolves a user's column choice to a 0-based index.
pub(crate) fn resolve(
    file: &str,
    names: Option<&[ColumnName]>,
    columns: usize,
    choice: &ColumnRef,
) -> Result<usize, ImportError> {
    let available =
        || names.map_or(String::new(), |n| n.iter().map(|c| format!("'{}'", c.raw)).collect::<Vec<_>>().join(", "));
    match choice {
        ColumnRef::Index(i) if *i < columns => Ok(*i),
        ColumnRef::Index(i) => {
            Err(ImportError::NoSuchColumn { file: file.to_owned(), column: i + 1, available: columns })
        }
        ColumnRef::Name(name) => {
            let Some(names) = names else {
                return Err(ImportError::BadSetting {
                    file: file.to_owned(),
                    what: "column".to_owned(),
                    value: format!("'{name}'"),
                    expected: "a column number: the file has no header line to find names in".to_owned(),
                });
            };
            let norm = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ").to_lowercase();
            let wanted = norm(name);
            let found = |f: &dyn Fn(&ColumnName) -> bool| {
                names.iter().enumerate().filter(|(_, n)| f(n)).map(|(i, _)| i).collect::<Vec<_>>()
            };
            for matching in [
                found(&|n| norm(&n.raw) == wanted),
                found(&|n| norm(&n.label) == wanted),
                found(&|n| norm(&n.raw).contains(&wanted)),
            ] {
                match matching.as_slice() {
                    [one] => return Ok(*one),
                    [] => continue,
                    several => {
                        return Err(ImportError::BadSetting {
                            file: file.to_owned(),
                            what: "column name".to_owned(),
                            value: format!("'{name}'"),
                            expected: format!(
                                "one column, but it matches {}",
                                several.iter().map(|&i| format!("'{}'", names[i].raw)).collect::<Vec<_>>().join(", ")
                            ),
                        })
                    }
                }
            }
            Err(ImportError::NoSuchColumnName { file: file.to_owned(), name: name.clone(), available: available() })
        }
    }
}

/// Why no height column could be chosen: the import asks the user, showing these candidates (0-based).
#[derive(Debug, Clone)]
pub(crate) struct Undecided {
    pub reason: &'static str,
    pub candidates: Vec<usize>,
}

/// Chooses the chainage and height columns and the side channels.
pub(crate) fn choose(
    file: &str,
    names: Option<&[ColumnName]>,
    evidence: &[Evidence],
    chainage_set: Option<usize>,
    height_set: Option<usize>,
) -> Result<Result<Choice, Undecided>, ImportError> {
    let columns = evidence.len();
    let name = |c: usize| names.and_then(|n| n.get(c));
    let role = |c: usize| name(c).map_or(Role::Other, |n| n.role);

    let (chainage, chainage_because) = match chainage_set {
        Some(c) => (c, "as set".to_owned()),
        None => {
            let named: Vec<usize> =
                (0..columns).filter(|&c| role(c) == Role::Chainage && evidence[c].numeric()).collect();
            let km_plus_m =
                |c: &usize| evidence[*c].km_plus_m > 0 || name(*c).is_some_and(|n| n.unit == Some(NamedUnit::KmPlusM));
            if let Some(&c) = named.iter().find(|c| km_plus_m(c)).or(named.first()) {
                (c, "from its name".to_owned())
            } else if let Some(c) = (0..columns).find(|c| evidence[*c].km_plus_m > 0) {
                (c, "written as km+m".to_owned())
            } else if let Some(c) = (0..columns).find(|&c| {
                evidence[c].numeric() && evidence[c].monotonic() && role(c) == Role::Other && names.is_none()
            }) {
                (c, "the first column that runs one way".to_owned())
            } else {
                (0, "the first column".to_owned())
            }
        }
    };
    let chainage_km_plus_m = evidence.get(chainage).is_some_and(|e| e.km_plus_m > 0)
        || name(chainage).is_some_and(|n| n.unit == Some(NamedUnit::KmPlusM));

    // Height candidates: not the chainage, a length (or no unit), numbers not outnumbered by words (a column
    // may be empty in the first rows).
    let usable = |c: usize| {
        c != chainage
            && evidence[c].numbers.len() >= evidence[c].words.max(1)
            && length_or_none(name(c).and_then(|n| n.unit))
    };
    let undecided = |reason, candidates: &[usize]| Ok(Err(Undecided { reason, candidates: candidates.to_vec() }));
    let plausible_height = |c: usize| height_unit_for(evidence[c].median(), name(c).and_then(|n| n.unit)).is_some();
    let wire = |c: usize| name(c).and_then(|n| n.wire);
    let (height, height_because) = match height_set {
        Some(c) => (c, "as set".to_owned()),
        None => {
            let named: Vec<usize> = (0..columns)
                .filter(|&c| matches!(role(c), Role::Height | Role::Irregularity) && usable(c) && wire(c) != Some(2))
                .collect();
            let named_plausible: Vec<usize> =
                named.iter().copied().filter(|&c| role(c) == Role::Irregularity || plausible_height(c)).collect();
            match (named.as_slice(), named_plausible.as_slice()) {
                (_, [one]) => (*one, "from its name and values".to_owned()),
                ([one], []) => (*one, "from its name".to_owned()),
                (_, several @ [_, _, ..]) => {
                    return undecided("several columns have a height's name and a height's values", several)
                }
                ([], _) => {
                    let unnamed: Vec<usize> = (0..columns).filter(|&c| usable(c) && role(c) == Role::Other).collect();
                    let by_values: Vec<usize> = unnamed.iter().copied().filter(|&c| plausible_height(c)).collect();
                    match (unnamed.as_slice(), by_values.as_slice()) {
                        (_, [one]) => (*one, "from its values (a wire height above rail)".to_owned()),
                        ([one], []) => (*one, "the only other column of numbers".to_owned()),
                        ([], []) => {
                            let fallback = if chainage == 0 { 1 } else { 0 };
                            if fallback >= columns || names.is_some() {
                                let numeric: Vec<usize> =
                                    (0..columns).filter(|&c| c != chainage && evidence[c].numeric()).collect();
                                return undecided("no column has a height's name or a height's values", &numeric);
                            }
                            (fallback, "the column beside the chainage".to_owned())
                        }
                        (_, []) => {
                            return undecided("no column is named as a height and none has a height's values", &unnamed)
                        }
                        (_, several) => return undecided("several columns have a height's values", several),
                    }
                }
                (several, []) => {
                    return undecided("several columns have a height's name but none a height's values", several)
                }
            }
        }
    };
    for (c, what) in [(chainage, "chainage"), (height, "height")] {
        if let Some(n) = name(c).filter(|n| n.unit.is_some_and(|u| u.metres().is_none())) {
            return Err(ImportError::BadSetting {
                file: file.to_owned(),
                what: format!("{what} column"),
                value: format!("{} '{}'", c + 1, n.raw),
                expected: format!(
                    "a column of lengths: its unit {} is not a length",
                    n.unit_text.as_deref().unwrap_or("?")
                ),
            });
        }
    }
    if chainage == height {
        return Err(ImportError::BadSetting {
            file: file.to_owned(),
            what: "column choice".to_owned(),
            value: format!(
                "chainage and height both column {}{}",
                chainage + 1,
                name(chainage).map_or(String::new(), |n| format!(" '{}'", n.raw))
            ),
            expected: "two different columns".to_owned(),
        });
    }

    // Side channels: the second wire's height, stagger, wear, speed, supports.
    let height_unit = name(height).and_then(|n| match n.unit {
        Some(NamedUnit::Length(u)) => Some(u),
        _ => None,
    });
    let mut channels = Vec::new();
    for c in (0..columns).filter(|&c| c != chainage && c != height) {
        let Some(n) = name(c) else { continue };
        let role = match n.role {
            Role::Height if n.wire == Some(2) && wire(height) != Some(2) && evidence[c].words == 0 => {
                ChannelRole::SecondWire
            }
            r => match ChannelRole::from_role(r) {
                Some(role) if role.is_mark() || evidence[c].words == 0 => role,
                _ => continue,
            },
        };
        channels.push(ChannelSpec {
            column: c,
            name: n.raw.clone(),
            role,
            wire: n.wire,
            scale: channel_scale(role, n.unit, height_unit),
        });
    }
    Ok(Ok(Choice { chainage, chainage_km_plus_m, height, height_because, chainage_because, channels }))
}
