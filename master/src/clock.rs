//! A cheap clock for timing every FMI call. With 0D components a call takes tens of
//! nanoseconds, and `Instant::now` (about 20 ns through the vDSO) read twice per call was most
//! of what the summary booked to the components. On x86-64 with an invariant time-stamp
//! counter (CPUID 8000_0007h, EDX bit 8) a read is `rdtsc`; elsewhere it is nanoseconds of
//! `Instant`. Ticks become seconds at the rate measured over the run against `Instant`.
//! An invariant counter runs at one rate on every core; a call that moves between cores of
//! one socket reads counters the kernel keeps in step. (Across sockets, or under a kernel that
//! has marked the counter unstable, an interval could come out short; `saturating_sub` then
//! books 0 rather than wrapping.)

use std::sync::OnceLock;
use std::time::Instant;

/// The process's reference instant, and whether ticks are the time-stamp counter's.
fn origin() -> &'static (Instant, bool) {
    static ORIGIN: OnceLock<(Instant, bool)> = OnceLock::new();
    ORIGIN.get_or_init(|| (Instant::now(), invariant_tsc()))
}

#[cfg(target_arch = "x86_64")]
fn invariant_tsc() -> bool {
    use std::arch::x86_64::__cpuid;
    // Leaf 8000_0000h gives the highest extended leaf, so 8000_0007h is read only where it
    // exists.
    __cpuid(0x8000_0000).eax >= 0x8000_0007 && __cpuid(0x8000_0007).edx & (1 << 8) != 0
}

#[cfg(not(target_arch = "x86_64"))]
fn invariant_tsc() -> bool {
    false
}

/// The current tick count.
#[inline]
pub fn ticks() -> u64 {
    let (start, tsc) = origin();
    #[cfg(target_arch = "x86_64")]
    if *tsc {
        // SAFETY: rdtsc has no preconditions; an invariant counter runs at a constant rate.
        return unsafe { std::arch::x86_64::_rdtsc() };
    }
    let _ = tsc;
    start.elapsed().as_nanos() as u64
}

/// Converts tick counts to seconds: the tick rate measured from its creation to each call.
pub struct Rate {
    instant: Instant,
    ticks: u64,
}

impl Rate {
    pub fn start() -> Rate {
        Rate { instant: Instant::now(), ticks: ticks() }
    }

    /// `count` ticks in seconds.
    pub fn seconds(&self, count: u64) -> f64 {
        let (elapsed, passed) = (self.instant.elapsed().as_secs_f64(), ticks().saturating_sub(self.ticks));
        if passed == 0 {
            return 0.0;
        }
        count as f64 * elapsed / passed as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_measure_a_sleep_in_seconds() {
        let rate = Rate::start();
        let t0 = ticks();
        std::thread::sleep(std::time::Duration::from_millis(50));
        let t1 = ticks();
        let s = rate.seconds(t1 - t0);
        // The sleep is at least 50 ms; a loaded machine can stretch it, not shrink it.
        assert!((0.049..0.5).contains(&s), "{s} s for a 50 ms sleep");
    }
}
