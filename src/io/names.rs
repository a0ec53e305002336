//! What a column's header name says: its label, its unit, which wire it belongs to, and the role the label's
//! words give it, in the languages inspection systems write.
//!
//! A name is read as `[group.]label [unit]`: a group prefix such as `Over Head Line Geometry and Wear.` is
//! dropped (it is shared by many columns and says nothing of one), the unit is the last bracketed part (`[mm]`,
//! `(km/h)`) or a trailing `_mm`-style word, and the wire number is a trailing `1` or `2` of the label
//! (`Korkeus 1`, `height2`). Role words are matched whole, or as the start or end of a compound word
//! (`Fahrdrahthöhe`, `Ajonopeus`, `Pylväsnumero`) when they have four letters or more, or anywhere for words in
//! scripts written without spaces (`导高`, `高さ`).

use serde::{Deserialize, Serialize};

use super::settings::LengthUnit;

/// What a column holds, as its name tells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    Chainage,
    /// A contact-wire height above rail.
    Height,
    /// A ready irregularity (deviation from nominal).
    Irregularity,
    Stagger,
    /// Wear or residual thickness of the contact wire.
    Wear,
    /// The measuring car's speed.
    Speed,
    /// Pole, mast or support marks.
    Support,
    /// The track's name or number.
    Track,
    /// The line's name or number.
    Line,
    /// Nothing the import uses (counters, coordinates, temperatures, status flags).
    Other,
}

impl Role {
    pub fn describe(self) -> &'static str {
        match self {
            Role::Chainage => "chainage",
            Role::Height => "contact-wire height",
            Role::Irregularity => "irregularity",
            Role::Stagger => "stagger",
            Role::Wear => "wear / residual thickness",
            Role::Speed => "car speed",
            Role::Support => "support marks",
            Role::Track => "track",
            Role::Line => "line",
            Role::Other => "not used",
        }
    }
}

/// A unit written in a header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NamedUnit {
    Length(LengthUnit),
    /// Centimetres (read as a length of 0.01 m).
    Cm,
    /// Chainage written as kilometres plus metres (`194+0418.00`).
    KmPlusM,
    KmPerHour,
    MetresPerSecond,
    /// Anything else (degrees, °C, m/s2, N, %): not a length.
    Other,
}

impl NamedUnit {
    /// Metres per unit, for units of length.
    pub fn metres(self) -> Option<f64> {
        match self {
            NamedUnit::Length(u) => Some(u.to_m()),
            NamedUnit::Cm => Some(0.01),
            NamedUnit::KmPlusM => Some(1.0),
            _ => None,
        }
    }
}

/// A header name taken apart.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnName {
    /// The name as written (quotes and spaces trimmed).
    pub raw: String,
    /// Without the group prefix and the unit.
    pub label: String,
    /// The unit as written (`mm`, `Km/h`), if any.
    pub unit_text: Option<String>,
    pub unit: Option<NamedUnit>,
    /// Wire 1 or 2, from a trailing number of the label.
    pub wire: Option<u8>,
    pub role: Role,
}

impl ColumnName {
    pub fn parse(raw: &str) -> ColumnName {
        let raw = raw.trim().trim_matches('"').trim().to_owned();
        let leaf = leaf(&raw);
        let (label, unit_text) = split_unit(leaf);
        let unit = unit_text.as_deref().map(read_unit);
        let words = words(&label);
        let wire = wire_number(&words);
        let role = role(&words, unit);
        ColumnName { label, unit_text, unit, wire, role, raw }
    }

    /// A height only by a weak word (`z`, `h`, `cw`, `wire`, `elevation`): such a column may as well hold an
    /// irregularity, which magnitudes then decide.
    pub fn weak_height(&self) -> bool {
        self.role == Role::Height
            && words(&self.label)
                .iter()
                .all(|w| WEAK_HEIGHT.contains(&w.as_str()) || w.chars().all(|c| c.is_ascii_digit()))
    }
}

const WEAK_HEIGHT: [&str; 6] = ["z", "h", "cw", "wire", "elevation", "contact"];

/// The part after a group prefix: `Group.Sub.Name [mm]` gives `Name [mm]`. A dot between digits (a decimal)
/// or inside brackets does not count.
fn leaf(name: &str) -> &str {
    let bytes = name.as_bytes();
    let mut depth = 0i32;
    let mut cut = 0;
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'[' | b'(' => depth += 1,
            b']' | b')' => depth -= 1,
            b'.' if depth == 0 => {
                let letter_after = name[i + 1..].chars().next().is_some_and(char::is_alphabetic);
                let letter_before = name[..i].chars().next_back().is_some_and(|c| c.is_alphabetic() || c == ')');
                if letter_after && letter_before {
                    cut = i + 1;
                }
            }
            _ => {}
        }
    }
    name[cut..].trim()
}

/// Label and unit: the last `[...]` or `(...)` part, else a trailing `_mm`, ` m`, `-km` word.
fn split_unit(name: &str) -> (String, Option<String>) {
    let trimmed = name.trim_end();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if trimmed.ends_with(close) {
            if let Some(start) = trimmed.rfind(open) {
                let unit = trimmed[start + 1..trimmed.len() - 1].trim().to_owned();
                let label = trimmed[..start].trim().to_owned();
                if !label.is_empty() {
                    return (label, (!unit.is_empty()).then_some(unit));
                }
            }
        }
    }
    if let Some(at) = trimmed.rfind(['_', ' ', '-']) {
        let (label, unit) = (&trimmed[..at], &trimmed[at + 1..]);
        if !label.trim().is_empty() && matches!(read_unit(unit), NamedUnit::Length(_) | NamedUnit::KmPerHour) {
            return (label.trim().to_owned(), Some(unit.to_owned()));
        }
    }
    (trimmed.to_owned(), None)
}

fn read_unit(unit: &str) -> NamedUnit {
    let u: String = unit.trim().to_lowercase().chars().filter(|c| !c.is_whitespace()).collect();
    match u.as_str() {
        "mm" | "мм" | "毫米" => NamedUnit::Length(LengthUnit::Mm),
        "m" | "meter" | "metre" | "meters" | "metres" | "м" => NamedUnit::Length(LengthUnit::M),
        "km" | "км" => NamedUnit::Length(LengthUnit::Km),
        "cm" => NamedUnit::Cm,
        "km+m" | "km+mm" | "km,m" | "kmm" => NamedUnit::KmPlusM,
        "km/h" | "kmh" | "kph" | "km/t" | "км/ч" => NamedUnit::KmPerHour,
        "m/s" | "mps" => NamedUnit::MetresPerSecond,
        _ => NamedUnit::Other,
    }
}

fn words(label: &str) -> Vec<String> {
    label.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()).map(str::to_lowercase).collect()
}

/// A trailing wire number: a last word `1` or `2`, or a word ending in one after letters (`cw2`).
fn wire_number(words: &[String]) -> Option<u8> {
    let last = words.last()?;
    let digit = |s: &str| match s {
        "1" => Some(1),
        "2" => Some(2),
        _ => None,
    };
    if words.len() > 1 {
        if let Some(n) = digit(last) {
            return Some(n);
        }
    }
    let stem = last.trim_end_matches(|c: char| c.is_ascii_digit());
    let tail = &last[stem.len()..];
    (!stem.is_empty() && stem.chars().all(char::is_alphabetic)).then(|| digit(tail)).flatten()
}

/// Role words, by language. Checked in this order: the first role with a matching word wins, so that
/// `contact wire stagger` is a stagger, not a height.
const ROLES: &[(Role, &[&str])] = &[
    (
        Role::Speed,
        &[
            "speed",
            "velocity",
            "geschwindigkeit",
            "vitesse",
            "velocità",
            "velocita",
            "velocidad",
            "nopeus",
            "hastighet",
            "prędkość",
            "predkosc",
            "rychlost",
            "snelheid",
            "速度",
            "скорость",
        ],
    ),
    (
        Role::Stagger,
        &[
            "stagger",
            "zigzag",
            "zig",
            "siksak",
            "sicksack",
            "seitenlage",
            "désaxement",
            "desaxement",
            "poligonazione",
            "descentramiento",
            "sidoläge",
            "lateral",
            "odsunięcie",
            "拉出值",
            "拉出",
            "偏位",
            "зигзаг",
        ],
    ),
    (
        Role::Wear,
        &[
            "wear",
            "thickness",
            "kuluma",
            "paksuus",
            "restdicke",
            "abnutzung",
            "verschleiß",
            "verschleiss",
            "usure",
            "usura",
            "desgaste",
            "slitage",
            "zużycie",
            "zuzycie",
            "opotřebení",
            "磨耗",
            "磨损",
            "残存径",
            "износ",
        ],
    ),
    (
        Role::Support,
        &[
            "pole",
            "mast",
            "support",
            "pylväs",
            "pylvas",
            "stolpe",
            "poteau",
            "palo",
            "słup",
            "slup",
            "sloup",
            "支柱",
            "电杆",
            "電柱",
            "опора",
            "cantilever",
            "ausleger",
        ],
    ),
    (Role::Track, &["track", "gleis", "voie", "binario", "raide", "spår", "spor", "股道"]),
    (Role::Line, &["strecke", "ligne", "linea", "linja", "linie", "线路"]),
    (
        Role::Irregularity,
        &[
            "cwi",
            "irregularity",
            "irregularities",
            "deviation",
            "dev",
            "abweichung",
            "écart",
            "ecart",
            "poikkeama",
            "不平顺",
        ],
    ),
    (
        Role::Chainage,
        &[
            "chainage",
            "km",
            "kilometrierung",
            "kilometer",
            "kilometre",
            "kilometrage",
            "location",
            "pk",
            "sijainti",
            "distance",
            "dist",
            "position",
            "pos",
            "station",
            "stationing",
            "progressiva",
            "chilometrica",
            "kilometraż",
            "kilometraz",
            "staničení",
            "staniceni",
            "километраж",
            "пикет",
            "里程",
            "キロ程",
            "位置",
            "x",
        ],
    ),
    (
        Role::Height,
        &[
            "height",
            "höhe",
            "hoehe",
            "hauteur",
            "altezza",
            "altura",
            "korkeus",
            "höjd",
            "hojd",
            "høyde",
            "højde",
            "hoogte",
            "wysokość",
            "wysokosc",
            "výška",
            "vyska",
            "magasság",
            "高度",
            "高さ",
            "导高",
            "導高",
            "высота",
            "elevation",
            "z",
            "h",
            "cw",
            "wire",
        ],
    ),
];

fn matches(word: &str, key: &str) -> bool {
    if word == key {
        return true;
    }
    if !key.is_ascii() && key.chars().any(|c| c as u32 >= 0x2E80) {
        return word.contains(key);
    }
    key.chars().count() >= 4 && (word.starts_with(key) || word.ends_with(key))
}

fn role(words: &[String], unit: Option<NamedUnit>) -> Role {
    if matches!(unit, Some(NamedUnit::KmPerHour | NamedUnit::MetresPerSecond)) {
        return Role::Speed;
    }
    if unit == Some(NamedUnit::KmPlusM) {
        return Role::Chainage;
    }
    // One- and two-letter keys (`x`, `z`, `h`, `km`, `pk`) name a column only when they are its whole label
    // (besides a wire number): `Kiihtyvyys Z` is an acceleration, not a height.
    let alone = words.iter().filter(|w| !w.chars().all(|c| c.is_ascii_digit())).count() == 1;
    for &(role, keys) in ROLES {
        if words.iter().any(|w| keys.iter().any(|k| (alone || k.chars().count() > 2) && matches(w, k))) {
            return role;
        }
    }
    // A bare `line` is the line's name; `Over Head Line ...` was a group prefix, already dropped.
    if words.len() == 1 && words[0] == "line" {
        return Role::Line;
    }
    Role::Other
}

/// Key and value of a metadata line, and what it names when it is the run's date, track or line.
pub fn metadata_kind(key: &str) -> Option<&'static str> {
    let w = words(key);
    let any = |keys: &[&str]| w.iter().any(|x| keys.iter().any(|k| matches(x, k)));
    if any(&["date", "datum", "päivämäärä", "fecha", "data", "日期", "дата", "running"]) {
        Some("run date")
    } else if any(&["track", "gleis", "voie", "binario", "raide", "spår", "raide"]) {
        Some("track")
    } else if any(&["line", "strecke", "ligne", "linea", "rata", "linja", "linie", "bana", "线路"]) {
        Some("line")
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn role_of(name: &str) -> (Role, Option<u8>, Option<NamedUnit>) {
        let n = ColumnName::parse(name);
        (n.role, n.wire, n.unit)
    }

    #[test]
    fn inspection_export_names_in_many_languages() {
        use LengthUnit::*;
        use NamedUnit::*;
        let g = "Over Head Line Geometry and Wear.";
        let cases: &[(&str, Role, Option<u8>, Option<NamedUnit>)] = &[
            ("SSCount", Role::Other, None, None),
            ("Location [km+m]", Role::Chainage, None, Some(KmPlusM)),
            ("Latitude", Role::Other, None, None),
            ("Ajonopeus [Km/h]", Role::Speed, None, Some(KmPerHour)),
            (&format!("{g}Siksak 1 [mm]"), Role::Stagger, Some(1), Some(Length(Mm))),
            (&format!("{g}Korkeus 2 [mm]"), Role::Height, Some(2), Some(Length(Mm))),
            (&format!("{g}Jäännöspaksuus 1 [mm]"), Role::Wear, Some(1), Some(Length(Mm))),
            ("Kiihtyvyys Z [m/s2]", Role::Other, None, Some(NamedUnit::Other)),
            ("Pylväsnumero", Role::Support, None, None),
            ("Kilometrierung [km]", Role::Chainage, None, Some(Length(Km))),
            ("Fahrdrahthöhe [m]", Role::Height, None, Some(Length(M))),
            ("Seitenlage [mm]", Role::Stagger, None, Some(Length(Mm))),
            ("PK", Role::Chainage, None, None),
            ("Désaxement (mm)", Role::Stagger, None, Some(Length(Mm))),
            ("chainage_km", Role::Chainage, None, Some(Length(Km))),
            ("height_mm", Role::Height, None, Some(Length(Mm))),
            ("导高 (mm)", Role::Height, None, Some(Length(Mm))),
            ("高さ [mm]", Role::Height, None, Some(Length(Mm))),
            ("Высота [мм]", Role::Height, None, Some(Length(Mm))),
            ("cwi_m", Role::Irregularity, None, Some(Length(M))),
            ("x", Role::Chainage, None, None),
            ("Track", Role::Track, None, None),
            ("height2", Role::Height, Some(2), None),
        ];
        for (name, role, wire, unit) in cases {
            assert_eq!(role_of(name), (*role, *wire, *unit), "{name}");
        }
        assert_eq!(ColumnName::parse(&format!("{g}Korkeus 1 [mm]")).label, "Korkeus 1");
        assert!(ColumnName::parse("z").weak_height() && !ColumnName::parse("Korkeus 1 [mm]").weak_height());
    }

    #[test]
    fn metadata_keys() {
        assert_eq!(metadata_kind("Running Date"), Some("run date"));
        assert_eq!(metadata_kind("Strecke"), Some("line"));
        assert_eq!(metadata_kind("Voie"), Some("track"));
        assert_eq!(metadata_kind("Messzug"), None);
    }
}
