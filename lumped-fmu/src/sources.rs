//! Prescribed signals: the seed's inflow waveform and the pressure pulse of the tube benchmark.
//! Both are exact functions of time, so they have no integration error at any step.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// The seed's Fig. 3 inflow: a half-sine during systole, no flow in diastole.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HalfSineInflow {
    /// Cardiac period (s).
    pub period: f64,
    /// Duration of systole (s).
    pub systole: f64,
    /// Peak flow (cm³/s).
    pub q_max: f64,
}

impl HalfSineInflow {
    /// From cardiac output (cm³/s, the mean flow), heart rate (beats/min) and the fraction of the
    /// cycle in systole. The mean of the half-sine over a cycle is q_max (2/π) f, so
    /// q_max = CO π / (2 f).
    pub fn new(cardiac_output: f64, heart_rate: f64, systolic_fraction: f64) -> Self {
        let period = 60.0 / heart_rate;
        HalfSineInflow {
            period,
            systole: systolic_fraction * period,
            q_max: cardiac_output * PI / (2.0 * systolic_fraction),
        }
    }

    pub fn flow(&self, t: f64) -> f64 {
        let s = t.rem_euclid(self.period);
        if s < self.systole {
            self.q_max * (PI * s / self.systole).sin()
        } else {
            0.0
        }
    }

    /// dQ/dt (one-sided at the kinks: the systolic slope at their start, 0 in diastole).
    pub fn flow_rate(&self, t: f64) -> f64 {
        let s = t.rem_euclid(self.period);
        if s < self.systole {
            self.q_max * PI / self.systole * (PI * s / self.systole).cos()
        } else {
            0.0
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PulseShape {
    /// The amplitude from onset for the duration, zero before and after.
    Rectangular,
    /// A raised cosine, A (1 − cos(2π s/T))/2 for s in [0, T]: the same duration, no jumps.
    Cosine,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PressurePulse {
    /// Amplitude (dyn/cm²).
    pub amplitude: f64,
    /// Duration (s).
    pub duration: f64,
    /// Time the pulse starts (s).
    pub onset: f64,
    pub shape: PulseShape,
}

impl PressurePulse {
    pub fn pressure(&self, t: f64) -> f64 {
        let s = t - self.onset;
        if !(0.0..self.duration).contains(&s) {
            return 0.0;
        }
        match self.shape {
            PulseShape::Rectangular => self.amplitude,
            PulseShape::Cosine => 0.5 * self.amplitude * (1.0 - (2.0 * PI * s / self.duration).cos()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_sine_has_the_cardiac_output_as_its_mean() {
        let w = HalfSineInflow::new(5000.0 / 60.0, 67.0, 1.0 / 3.0);
        let n = 300_000;
        let h = w.period / n as f64;
        let mean: f64 = (0..n).map(|k| w.flow((k as f64 + 0.5) * h)).sum::<f64>() / n as f64;
        assert!((mean - 5000.0 / 60.0).abs() < 1e-6, "{mean}");
        assert_eq!(w.flow(0.5 * w.period), 0.0);
        assert!((w.flow(w.systole / 2.0) - w.q_max).abs() < 1e-9);
    }

    #[test]
    fn pulse_shapes() {
        let p = PressurePulse { amplitude: 1.3332e4, duration: 3e-3, onset: 0.0, shape: PulseShape::Rectangular };
        assert_eq!(p.pressure(1e-3), 1.3332e4);
        assert_eq!(p.pressure(3.1e-3), 0.0);
        let c = PressurePulse { shape: PulseShape::Cosine, ..p };
        assert!((c.pressure(1.5e-3) - 1.3332e4).abs() < 1e-9);
        assert!(c.pressure(1e-9) < 1e-6);
    }
}
