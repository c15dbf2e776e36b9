//! Write failures a researcher can fix, named in plain words: a full disk, a
//! file-size limit, a read-only or forbidden folder. The OS error alone
//! ("os error 28") says little at 3 a.m.; the hint says what to do, and that
//! what was stored before is kept.

use std::io;

/// What to do about the first I/O error in `e`'s chain that has a known cause.
pub fn hint(e: &anyhow::Error) -> Option<&'static str> {
    e.chain()
        .filter_map(|c| c.downcast_ref::<io::Error>())
        .find_map(|io| io.raw_os_error().and_then(hint_for))
}

/// The error chain, then the hint if there is one.
pub fn describe(e: &anyhow::Error) -> String {
    match hint(e) {
        Some(h) => format!("{e:#}\n  hint: {h}"),
        None => format!("{e:#}"),
    }
}

fn hint_for(code: i32) -> Option<&'static str> {
    match code {
        libc::ENOSPC | libc::EDQUOT => Some(
            "the disk (or quota) is full: free some space (`df -h`) and rerun the same command; \
             finished jobs and checkpoints are kept",
        ),
        libc::EFBIG => Some(
            "a file grew past the file-size limit (`ulimit -f`): raise it and rerun the same \
             command; finished jobs and checkpoints are kept",
        ),
        libc::EROFS => Some(
            "the folder is on a read-only file system: remount it read-write, or give a \
             writable folder with --results / --scratch",
        ),
        libc::EACCES | libc::EPERM => Some(
            "permission denied: make the folder writable for this user, or give another \
             with --results / --scratch",
        ),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    fn failed(code: i32) -> anyhow::Error {
        Err::<(), _>(io::Error::from_raw_os_error(code))
            .context("writing results/SHA256SUMS")
            .context("training job abc")
            .unwrap_err()
    }

    #[test]
    fn a_full_disk_a_size_limit_and_a_read_only_folder_are_named() {
        for (code, want) in [
            (libc::ENOSPC, "the disk (or quota) is full"),
            (libc::EFBIG, "file-size limit"),
            (libc::EROFS, "read-only file system"),
        ] {
            let text = describe(&failed(code));
            assert!(
                text.starts_with("training job abc: writing results/SHA256SUMS: ")
                    && text.contains(want),
                "{text}"
            );
        }
        assert_eq!(hint(&failed(libc::ENOENT)), None);
        assert_eq!(describe(&anyhow::anyhow!("plain")), "plain");
    }
}
