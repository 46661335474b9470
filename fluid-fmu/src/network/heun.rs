//! The two updates of Heun's method over one vessel's cells, compiled for AVX2 where the CPU
//! has it (the same bits: Rust does not contract a·b + c into an FMA).

/// The Euler stage: stage = now + dt rate.
pub fn euler(stage: &mut [f64], now: &[f64], rate: &[f64], dt: f64) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { euler_avx2(stage, now, rate, dt) };
    }
    euler_portable(stage, now, rate, dt)
}

/// The average: now = (now + stage + dt rate)/2. Returns whether every new value is positive
/// (an area that is not has made the step fail).
pub fn average(now: &mut [f64], stage: &[f64], rate: &[f64], dt: f64) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { average_avx2(now, stage, rate, dt) };
    }
    average_portable(now, stage, rate, dt)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn euler_avx2(stage: &mut [f64], now: &[f64], rate: &[f64], dt: f64) {
    euler_portable(stage, now, rate, dt)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn average_avx2(now: &mut [f64], stage: &[f64], rate: &[f64], dt: f64) -> bool {
    average_portable(now, stage, rate, dt)
}

#[inline(always)]
fn euler_portable(stage: &mut [f64], now: &[f64], rate: &[f64], dt: f64) {
    for ((s, x), r) in stage.iter_mut().zip(now).zip(rate) {
        *s = x + dt * r;
    }
}

#[inline(always)]
fn average_portable(now: &mut [f64], stage: &[f64], rate: &[f64], dt: f64) -> bool {
    // A flag OR-ed over the cells, not an early exit, so that the loop vectorizes; NaN counts
    // as not positive.
    let mut bad = false;
    for ((x, s), r) in now.iter_mut().zip(stage).zip(rate) {
        *x = 0.5 * (*x + s + dt * r);
        bad |= !(*x > 0.0);
    }
    !bad
}
