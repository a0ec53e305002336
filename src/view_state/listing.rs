//! Long lists in a sentence: a 250 km record has 167 overlaps, and a report that names every one is a wall of
//! numbers. The first few are named, the rest counted; the exports keep them all.

/// The first `shown` items joined by commas, then "and N more" for the rest.
pub fn first_of(items: &[String], shown: usize) -> String {
    let named = items[..items.len().min(shown)].join(", ");
    match items.len().saturating_sub(shown) {
        0 => named,
        rest => format!("{named} and {rest} more"),
    }
}

#[cfg(test)]
mod tests {
    use super::first_of;

    #[test]
    fn the_first_items_are_named_and_the_rest_counted() {
        let items: Vec<String> = (1..=12).map(|i| format!("{i} m")).collect();
        assert_eq!(first_of(&items[..3], 8), "1 m, 2 m, 3 m");
        assert_eq!(first_of(&items[..8], 8), "1 m, 2 m, 3 m, 4 m, 5 m, 6 m, 7 m, 8 m");
        assert_eq!(first_of(&items, 2), "1 m, 2 m and 10 more");
        assert_eq!(first_of(&[], 2), "");
    }
}
