//! What glcheck's integration tests share: running the `glcheck` binary with OSMesa
//! installed when it is missing (the project's own `install-osmesa.sh`, as CI runs it), and
//! with the LeakSanitizer suppressions of Mesa's own leaks (`lsan.supp`) for runs under
//! AddressSanitizer.

use std::io::Write;
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Writes to the real stderr: the test harness captures `eprintln!` of passing tests, and
/// this must be seen even when the test passes.
pub fn shout(text: &str) {
    let _ = std::io::stderr().write_all(text.as_bytes());
}

/// `LSAN_OPTIONS` for a child: the caller's options, plus the suppressions file. Mesa
/// leaks at exit, which LeakSanitizer would report as the child's failure (exit 1) in an
/// AddressSanitizer build; everything else keeps leak checking.
pub fn lsan_options() -> String {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/lsan.supp");
    match std::env::var("LSAN_OPTIONS") {
        Ok(o) if !o.is_empty() => format!("{o}:suppressions={file}"),
        _ => format!("suppressions={file}"),
    }
}

/// Runs glcheck with `args` on `driver`. When OSMesa is missing, installs it once with the
/// project's own script (`install-osmesa.sh`: apt, sudo when not root) and runs it again,
/// unless `GL_LIGHTING_ALLOW_NO_OSMESA=1` says a machine without Mesa is expected.
pub fn glcheck(args: &[&str], driver: &str) -> Output {
    let attempt = || {
        Command::new(env!("CARGO_BIN_EXE_gl-lighting-glcheck"))
            .args(args)
            .env("GALLIUM_DRIVER", driver)
            .env("LP_NUM_THREADS", "0")
            .env("LSAN_OPTIONS", lsan_options())
            .output()
            .expect("glcheck runs")
    };
    let out = attempt();
    if !missing_osmesa(&out) || allow_no_osmesa() {
        return out;
    }
    static INSTALLED: OnceLock<bool> = OnceLock::new();
    let installed = *INSTALLED.get_or_init(|| {
        shout("\n!!! OSMesa is missing: installing libosmesa6 (glcheck/install-osmesa.sh)\n");
        Command::new("bash")
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/install-osmesa.sh"))
            .status()
            .is_ok_and(|s| s.success())
    });
    if installed { attempt() } else { out }
}

/// Whether glcheck failed because libOSMesa could not be loaded.
pub fn missing_osmesa(out: &Output) -> bool {
    String::from_utf8_lossy(&out.stderr).contains("cannot load OSMesa")
}

/// Whether a machine without Mesa is expected (`GL_LIGHTING_ALLOW_NO_OSMESA=1`).
pub fn allow_no_osmesa() -> bool {
    std::env::var("GL_LIGHTING_ALLOW_NO_OSMESA").as_deref() == Ok("1")
}

/// When OSMesa is missing (and allowed to be), prints a banner and returns true: the
/// caller skips. When it is missing and not allowed, panics with the banner.
pub fn skip_without_osmesa(out: &Output, what: &str) -> bool {
    if !missing_osmesa(out) {
        return false;
    }
    let banner = format!(
        "\n{0}\n!!! OSMesa IS NOT INSTALLED: {what} was NOT verified.\n!!! {1}\n\
         !!! Install libosmesa6 (Debian/Ubuntu), or set GL_LIGHTING_ALLOW_NO_OSMESA=1.\n{0}\n",
        "!".repeat(78),
        String::from_utf8_lossy(&out.stderr).trim()
    );
    shout(&banner);
    assert!(allow_no_osmesa(), "{banner}");
    true
}
