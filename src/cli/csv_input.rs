//! The numeric CSV inputs of `rotcal simulate` and `rotcal calibrate`: a header row naming the
//! columns, then one record per line, comma separated. Blank lines and lines starting with `#`
//! are skipped. Every value must be a finite number; errors name the file, the line (counted
//! from 1) and the column.

use std::path::Path;

/// A parsed numeric CSV file.
#[derive(Debug, Clone)]
pub(crate) struct NumericCsv {
    /// Where it came from (for error messages).
    pub source: String,
    /// Column names of the header row (trimmed).
    pub header: Vec<String>,
    /// Line number of the header row, from 1.
    pub header_line: usize,
    /// The records, each with its line number.
    pub rows: Vec<Record>,
}

/// One record of a [`NumericCsv`].
#[derive(Debug, Clone)]
pub(crate) struct Record {
    /// Line number in the file, from 1.
    pub line: usize,
    /// One value per header column.
    pub values: Vec<f64>,
}

/// Reads and parses a file (see the module docs).
pub(crate) fn read(path: &Path) -> Result<NumericCsv, String> {
    let text = rotcal_core::files::read_text_file(path, rotcal_core::files::MAX_TEXT_FILE_BYTES)
        .map_err(|e| rotcal_core::CoreError::from_read(path, e).to_string())?;
    parse(&text, &path.display().to_string())
}

/// Parses CSV text (see the module docs); `source` names it in errors. A leading UTF-8
/// byte-order mark is skipped, and lines may end in LF, CRLF or a lone CR (old Mac files).
pub(crate) fn parse(text: &str, source: &str) -> Result<NumericCsv, String> {
    let text = text
        .strip_prefix('\u{feff}')
        .unwrap_or(text)
        .replace("\r\n", "\n")
        .replace('\r', "\n");
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((header_at, header_line)) = lines.next() else {
        return Err(format!("{source}: empty file (a header row is needed)"));
    };
    let header: Vec<String> = header_line
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    if let Some(c) = header.iter().position(|h| h.parse::<f64>().is_ok()) {
        return Err(format!(
            "{source}: the first row must be a header naming the columns, found the number '{}' in column {}",
            header[c],
            c + 1
        ));
    }
    let mut rows = Vec::new();
    for (line, text) in lines {
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() != header.len() {
            return Err(format!(
                "{source}:{line}: expected {} columns ({}), got {}",
                header.len(),
                header.join(","),
                fields.len()
            ));
        }
        let mut values = Vec::with_capacity(fields.len());
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| {
                format!(
                    "{source}:{line}, column {} ({}): '{f}' is not a number",
                    c + 1,
                    header[c]
                )
            })?;
            if !v.is_finite() {
                return Err(format!(
                    "{source}:{line}, column {} ({}): {f} is not allowed (values must be finite)",
                    c + 1,
                    header[c]
                ));
            }
            values.push(v);
        }
        rows.push(Record { line, values });
    }
    if rows.is_empty() {
        return Err(format!("{source}: no data rows after the header"));
    }
    Ok(NumericCsv {
        source: source.to_string(),
        header,
        header_line: header_at,
        rows,
    })
}

impl NumericCsv {
    /// Checks that the header names exactly `names` (case-insensitive), in order.
    pub fn expect_header(&self, names: &[&str]) -> Result<(), String> {
        let same = self.header.len() == names.len()
            && self
                .header
                .iter()
                .zip(names)
                .all(|(h, n)| h.eq_ignore_ascii_case(n));
        if same {
            Ok(())
        } else {
            Err(format!(
                "{}:{}: expected the header '{}', got '{}'",
                self.source,
                self.header_line,
                names.join(","),
                self.header.join(",")
            ))
        }
    }

    /// `"FILE:LINE"` of record `k`, for solver errors that name a record.
    pub fn at(&self, k: usize) -> String {
        format!("{}:{}", self.source, self.rows[k].line)
    }
}
