//! `generationDateAndTime`, reproducible: the same sources give the same
//! bytes. The date is, in this order, `SOURCE_DATE_EPOCH` (seconds since
//! 1970, the reproducible-builds convention), the commit date of `HEAD`
//! (`git log -1 --format=%ct`), or [`FALLBACK`] (no git, e.g. a source
//! tarball). The wall clock is never read.

/// The date without `SOURCE_DATE_EPOCH` or git: the zip epoch, the same
/// instant as the archive entries' fixed timestamps. The copy of the XML
/// kept in git carries it too, so that copy changes only with the table.
pub const FALLBACK: &str = "1980-01-01T00:00:00Z";

/// The `generationDateAndTime` of this build, as `YYYY-MM-DDThh:mm:ssZ`.
pub fn generation_date() -> Result<String, String> {
    if let Ok(text) = std::env::var("SOURCE_DATE_EPOCH") {
        let secs: i64 = text.trim().parse().map_err(|_| {
            format!("SOURCE_DATE_EPOCH = '{text}' is not an integer number of seconds")
        })?;
        return Ok(iso_utc(secs));
    }
    let git = std::process::Command::new("git")
        .args(["log", "-1", "--format=%ct"])
        .output();
    match git {
        Ok(out) if out.status.success() => {
            let text = String::from_utf8_lossy(&out.stdout);
            match text.trim().parse::<i64>() {
                Ok(secs) => Ok(iso_utc(secs)),
                Err(_) => Ok(FALLBACK.into()),
            }
        }
        _ => Ok(FALLBACK.into()),
    }
}

/// Seconds since 1970-01-01T00:00:00Z as an xs:dateTime in UTC.
pub fn iso_utc(secs: i64) -> String {
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The proleptic Gregorian date of a day count since 1970-01-01
/// (H. Hinnant's `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_instants() {
        // Reference instants, checked with `date -u -d @SECONDS`.
        assert_eq!(iso_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso_utc(315_532_800), FALLBACK);
        assert_eq!(iso_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso_utc(1_700_000_000), "2023-11-14T22:13:20Z");
        assert_eq!(iso_utc(4_102_444_799), "2099-12-31T23:59:59Z");
        assert_eq!(iso_utc(-1), "1969-12-31T23:59:59Z");
    }
}
