//! The process's own resource figures (its CPU time and its resident memory), and its panic handling: a panic in a
//! third-party crate caught by [`catch_panic`] becomes an error without a backtrace.
//!
//! CPU time: on a CPU adapter (lavapipe) the "GPU" work runs on this process's threads, so the CPU time the
//! process spends over a frame is the work the frame cost, and it moves far less than wall-clock timestamps when other
//! programs share the cores (they take wall time from us, not CPU time).

use std::time::Duration;

/// CPU time this process has used so far (all threads, user + system); `None` where the platform has no such clock.
pub fn process_cpu_time() -> Option<Duration> {
    #[cfg(unix)]
    {
        let mut now = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: `now` is a valid, writable timespec; CLOCK_PROCESS_CPUTIME_ID is a clock every POSIX system has.
        let status = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut now) };
        if status != 0 {
            return None;
        }
        Some(Duration::new(u64::try_from(now.tv_sec).ok()?, u32::try_from(now.tv_nsec).ok()?))
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// The process's resident set size in bytes (`VmRSS` of `/proc/self/status`; `None` where there is none).
pub fn process_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_grows_by_at_least_the_work_done() {
        // A fixed amount of work costs the same CPU time however loaded the machine is (load takes wall time, not
        // CPU time). 2e8 dependent multiply-adds take well over 20 ms on any current core. Other test threads of this
        // process can only add to the figure, so the lower bound holds under `cargo test`'s parallelism.
        let start = process_cpu_time().expect("a process CPU clock on this platform");
        let mut x = 1u64;
        for _ in 0..200_000_000u64 {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407));
        }
        let busy = process_cpu_time().expect("clock") - start;
        assert!(busy > Duration::from_millis(20), "{busy:?} for 2e8 multiply-adds (x = {x})");
    }

    #[test]
    fn resident_memory_counts_touched_pages() {
        let before = process_rss().expect("VmRSS on this platform");
        // 64 MiB written page by page must be resident while held (other test threads can only add to it).
        let block = vec![1u8; 64 << 20];
        let during = process_rss().expect("VmRSS");
        assert!(during >= before + (48 << 20), "{before} -> {during} bytes with 64 MiB held ({})", block[12345]);
    }
}

thread_local! {
    /// Whether this thread is inside [`catch_panic`] (the panic hook then prints nothing: the panic becomes an error).
    static CATCHING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Installs a panic hook that stays silent for panics [`catch_panic`] turns into errors (a third-party crate's bug
/// reported as our error, not as a backtrace) and keeps the previous hook for every other panic. The CLI calls it
/// once at start.
pub fn install_panic_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !CATCHING.with(std::cell::Cell::get) {
            previous(info);
        }
    }));
}

/// Runs `work`, turning a panic inside it into `Err(message)` (the panic's own text). For calls into third-party
/// crates (naga's backends, the GPU layer's) whose bugs must not end the process.
pub fn catch_panic<T>(work: impl FnOnce() -> T) -> Result<T, String> {
    let was = CATCHING.with(|c| c.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
    CATCHING.with(|c| c.set(was));
    result.map_err(|panic| panic_message(panic.as_ref()))
}

/// The text of a panic payload (`&str` or `String`; "no message" otherwise).
pub fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_owned())
}
