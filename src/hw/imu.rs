//! The IMU: where the trunk's measured roll and pitch come from (step 1 of
//! the control loop). Sources (`--imu`):
//!
//! - `none`: no IMU; the model's own trunk is the inclination.
//! - `sim`: an IMU simulated on the model's trunk (gyro from its angular
//!   velocity, accelerometer from its acceleration and gravity), through the
//!   same complementary filter as a real one.
//! - `mpu6050:/dev/i2c-N[@0xAA]` or `mpu9150:...`: an InvenSense MPU-6050 or
//!   MPU-9150 on Linux I2C (address 0x68 by default), built with
//!   `--features mpu`. Its axes must be those of the trunk: x right, y
//!   forward, z up (roll is about x, across the robot; pitch about y).
//! - `bus[:ID]`: robot mode only: an IMU device on the servo bus at id ID
//!   (200 by default), read with the servos over Protocol 1.0 (its control
//!   table is [`crate::hw::protocol::imu_reg`]): what `gait emulate
//!   --world` serves, and what an OpenCR-style board can.
//!
//! The complementary filter turns gyro and accelerometer samples into roll
//! and pitch: the gyro for fast changes, gravity for the long-term level.

use crate::robot::GRAVITY;

pub use crate::control::attitude::{ComplementaryFilter, FILTER_TIME_CONSTANT};
pub use crate::seam::{Imu, ImuInput};

/// Standard gravity, m/s².
const G: f64 = GRAVITY;

/// What `--imu` names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImuSpec {
    None,
    Sim,
    /// An MPU-6050 or MPU-9150 (`model` 6050 or 9150) on an I2C bus.
    Mpu {
        model: u16,
        bus: String,
        address: u16,
    },
    /// A device on the servo bus at this id (robot mode).
    Bus {
        id: u8,
    },
}

impl std::str::FromStr for ImuSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<ImuSpec, String> {
        let usage =
            "expected `none`, `sim`, `bus[:ID]`, or `mpu6050:/dev/i2c-N[@0xAA]` (or `mpu9150:...`)";
        match s {
            "none" => return Ok(ImuSpec::None),
            "sim" => return Ok(ImuSpec::Sim),
            "bus" => {
                return Ok(ImuSpec::Bus {
                    id: crate::hw::protocol::imu_reg::DEFAULT_ID,
                })
            }
            _ => {}
        }
        if let Some(id) = s.strip_prefix("bus:") {
            return id
                .parse::<u8>()
                .ok()
                .filter(|&id| id <= 253)
                .map(|id| ImuSpec::Bus { id })
                .ok_or_else(|| format!("IMU `{s}`: a bus id is 0 to 253"));
        }
        let (kind, rest) = s
            .split_once(':')
            .ok_or_else(|| format!("unknown IMU `{s}`: {usage}"))?;
        let model = match kind {
            "mpu6050" => 6050,
            "mpu9150" => 9150,
            _ => return Err(format!("unknown IMU `{kind}`: {usage}")),
        };
        let (bus, address) = match rest.split_once('@') {
            Some((bus, a)) => {
                let hex = a.strip_prefix("0x").unwrap_or(a);
                let address = u16::from_str_radix(hex, 16)
                    .ok()
                    .filter(|&a| a == 0x68 || a == 0x69)
                    .ok_or_else(|| {
                        format!("IMU address `{a}`: an MPU answers at 0x68 or 0x69 (AD0 high)")
                    })?;
                (bus, address)
            }
            None => (rest, 0x68),
        };
        if bus.is_empty() {
            return Err(format!("IMU `{s}` names no I2C bus: {usage}"));
        }
        Ok(ImuSpec::Mpu {
            model,
            bus: bus.to_string(),
            address,
        })
    }
}

/// Opens the IMU a spec names; `None` for `none`.
pub fn open(spec: &ImuSpec) -> Result<Option<Box<dyn Imu>>, String> {
    match spec {
        ImuSpec::None => Ok(None),
        ImuSpec::Sim => Err("--imu sim is simulated: the rig opens it (rig::open_imu)".into()),
        ImuSpec::Mpu {
            model,
            bus,
            address,
        } => open_mpu(*model, bus, *address),
        ImuSpec::Bus { .. } => {
            Err("--imu bus is a device on the servo bus: robot mode (--robot PORT) opens it".into())
        }
    }
}

#[cfg(feature = "mpu")]
fn open_mpu(model: u16, bus: &str, address: u16) -> Result<Option<Box<dyn Imu>>, String> {
    let dev = linux::I2c::open(bus, address)?;
    let mpu = Mpu::start(dev, model).map_err(|e| format!("MPU-{model} on {bus}: {e}"))?;
    Ok(Some(Box::new(mpu)))
}

#[cfg(not(feature = "mpu"))]
fn open_mpu(model: u16, bus: &str, _address: u16) -> Result<Option<Box<dyn Imu>>, String> {
    Err(format!(
        "the MPU-{model} on {bus} needs the I2C driver, which this build leaves out: \
         rebuild with `cargo build --release --features mpu`"
    ))
}

/// Register access to an MPU over some bus (Linux I2C, or a test's fake).
pub trait Registers {
    fn write_register(&mut self, register: u8, value: u8) -> Result<(), String>;
    /// Reads `out.len()` registers from `register` on.
    fn read_registers(&mut self, register: u8, out: &mut [u8]) -> Result<(), String>;
    /// Waits for a fresh sample (between the start-up's bias samples).
    fn wait_for_sample(&mut self) {}
}

/// MPU-6050 / MPU-9150 registers (InvenSense register map, rev. 4.2).
mod reg {
    pub const SMPLRT_DIV: u8 = 0x19;
    pub const CONFIG: u8 = 0x1A;
    pub const GYRO_CONFIG: u8 = 0x1B;
    pub const ACCEL_CONFIG: u8 = 0x1C;
    pub const ACCEL_XOUT_H: u8 = 0x3B;
    pub const PWR_MGMT_1: u8 = 0x6B;
    pub const WHO_AM_I: u8 = 0x75;
}

/// ±2 g full scale: 16384 LSB per g.
const ACCEL_LSB_PER_G: f64 = 16384.0;
/// ±250 °/s full scale: 131 LSB per °/s.
const GYRO_LSB_PER_DEG_S: f64 = 131.0;
/// Samples averaged for the gyro bias at start-up, 5 ms apart (the robot
/// must be still for that half second).
pub const BIAS_SAMPLES: usize = 100;

/// An MPU-6050 or MPU-9150 (its accelerometer and gyro; the MPU-9150's
/// magnetometer is not used: roll and pitch need only gravity).
pub struct Mpu<R: Registers> {
    regs: R,
    filter: ComplementaryFilter,
    gyro_bias: [f64; 3],
}

impl<R: Registers> Mpu<R> {
    /// Checks WHO_AM_I, wakes the sensor, sets ±2 g, ±250 °/s and the 44 Hz
    /// low-pass filter, and averages [`BIAS_SAMPLES`] gyro samples as its
    /// bias.
    pub fn start(mut regs: R, model: u16) -> Result<Mpu<R>, String> {
        let mut who = [0u8];
        regs.read_registers(reg::WHO_AM_I, &mut who)?;
        if who[0] & 0x7E != 0x68 {
            return Err(format!(
                "WHO_AM_I reads 0x{:02x}, not 0x68: no MPU-{model} at this address",
                who[0]
            ));
        }
        regs.write_register(reg::PWR_MGMT_1, 0x01)?; // awake, clock from the X gyro
        regs.write_register(reg::SMPLRT_DIV, 0)?;
        regs.write_register(reg::CONFIG, 3)?; // DLPF 44 Hz
        regs.write_register(reg::GYRO_CONFIG, 0)?; // ±250 °/s
        regs.write_register(reg::ACCEL_CONFIG, 0)?; // ±2 g
        let mut mpu = Mpu {
            regs,
            filter: ComplementaryFilter::new(FILTER_TIME_CONSTANT),
            gyro_bias: [0.0; 3],
        };
        let mut sum = [0.0; 3];
        for _ in 0..BIAS_SAMPLES {
            mpu.regs.wait_for_sample();
            let (gyro, _) = mpu.sample()?;
            for k in 0..3 {
                sum[k] += gyro[k];
            }
        }
        mpu.gyro_bias = sum.map(|s| s / BIAS_SAMPLES as f64);
        Ok(mpu)
    }

    /// One sample: gyro (rad/s, bias removed) and accelerometer (m/s²).
    pub fn sample(&mut self) -> Result<([f64; 3], [f64; 3]), String> {
        let mut raw = [0u8; 14];
        self.regs.read_registers(reg::ACCEL_XOUT_H, &mut raw)?;
        let word = |k: usize| f64::from(i16::from_be_bytes([raw[2 * k], raw[2 * k + 1]]));
        let accel = [0, 1, 2].map(|k| word(k) / ACCEL_LSB_PER_G * G);
        // Words 3 is the temperature; 4–6 the gyro.
        let gyro = [4, 5, 6].map(|k| (word(k) / GYRO_LSB_PER_DEG_S).to_radians());
        let gyro = [0, 1, 2].map(|k| gyro[k] - self.gyro_bias[k]);
        Ok((gyro, accel))
    }
}

impl<R: Registers> Imu for Mpu<R> {
    fn read(&mut self, _trunk: &ImuInput, dt: f64) -> Result<[f64; 2], String> {
        let (gyro, accel) = self.sample().map_err(|e| format!("the IMU: {e}"))?;
        Ok(self.filter.update(gyro, accel, dt))
    }
}

#[cfg(feature = "mpu")]
mod linux {
    use i2cdev::core::I2CDevice;
    use i2cdev::linux::LinuxI2CDevice;

    /// An I2C device through /dev/i2c-N.
    pub struct I2c(LinuxI2CDevice);

    impl I2c {
        pub fn open(bus: &str, address: u16) -> Result<I2c, String> {
            LinuxI2CDevice::new(bus, address)
                .map(I2c)
                .map_err(|e| format!("cannot open the IMU at {bus}@0x{address:02x}: {e}"))
        }
    }

    impl super::Registers for I2c {
        fn write_register(&mut self, register: u8, value: u8) -> Result<(), String> {
            self.0
                .smbus_write_byte_data(register, value)
                .map_err(|e| format!("I2C write of register 0x{register:02x}: {e}"))
        }

        fn read_registers(&mut self, register: u8, out: &mut [u8]) -> Result<(), String> {
            self.0
                .write(&[register])
                .and_then(|()| self.0.read(out))
                .map_err(|e| format!("I2C read of register 0x{register:02x}: {e}"))
        }

        /// 5 ms: the 44 Hz low-pass filter's delay, so that the 100 bias
        /// samples span half a second rather than repeat one reading.
        fn wait_for_sample(&mut self) {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A recording made by this test from a known motion: the trunk tilts
    /// to 10° of roll over 1 s, holds, then returns; 100 Hz; the gyro has a
    /// 0.02 rad/s bias and both sensors ±noise from a fixed pseudo-random
    /// sequence (so the samples are the same every run).
    fn recording() -> Vec<(f64, [f64; 3], [f64; 3])> {
        let mut seed = 12345u64;
        let mut noise = move |scale: f64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as f64 / f64::from(1u32 << 31) - 0.5) * 2.0 * scale
        };
        let roll_at = |t: f64| {
            let r = 10f64.to_radians();
            if t < 1.0 {
                r * t
            } else if t < 3.0 {
                r
            } else if t < 4.0 {
                r * (4.0 - t)
            } else {
                0.0
            }
        };
        (0..500)
            .map(|k| {
                let t = k as f64 * 0.01;
                let rate = (roll_at(t + 0.005) - roll_at(t - 0.005)) / 0.01;
                let roll = roll_at(t);
                let g = GRAVITY;
                let accel = [
                    noise(0.3),
                    g * roll.sin() + noise(0.3),
                    g * roll.cos() + noise(0.3),
                ];
                (
                    roll,
                    [rate + 0.02 + noise(0.01), noise(0.01) + 0.02, 0.0],
                    accel,
                )
            })
            .collect()
    }

    #[test]
    fn follows_a_tilt_within_half_a_degree_despite_bias_and_noise() {
        let mut f = ComplementaryFilter::new(0.49);
        let mut worst: f64 = 0.0;
        for (k, (truth, gyro, accel)) in recording().into_iter().enumerate() {
            let [roll, pitch] = f.update(gyro, accel, 0.01);
            if k >= 50 {
                // After the first half second the estimate has converged.
                worst = worst.max((roll - truth).abs());
                assert!(
                    pitch.abs() < 1f64.to_radians(),
                    "pitch {pitch} at sample {k}"
                );
            }
        }
        // τ = 0.49 s is α = 0.98 at 100 Hz. The gyro bias b leaves a steady
        // offset b·τ = 0.02 · 0.49 = 0.56°; the sensor noise adds about 0.1° (0.68°
        // measured). 0.8° bounds both; a filter that lost the accelerometer
        // would drift by degrees.
        assert!(
            worst < 0.8f64.to_radians(),
            "worst roll error {} deg",
            worst.to_degrees()
        );
    }

    #[test]
    fn gyro_only_drifts_and_the_filter_does_not() {
        let samples = recording();
        let mut integrated = 0.0;
        let mut f = ComplementaryFilter::new(0.49);
        for (_, gyro, accel) in &samples {
            integrated += gyro[0] * 0.01;
            f.update(*gyro, *accel, 0.01);
        }
        // 5 s of 0.02 rad/s bias: 0.1 rad (5.7°) of drift for the gyro alone.
        assert!(integrated.abs() > 0.09);
        assert!(
            f.roll.abs() < 1f64.to_radians(),
            "filter roll {} deg at rest",
            f.roll.to_degrees()
        );
    }

    #[test]
    fn specs_parse_and_bad_ones_say_what_is_expected() {
        assert_eq!("none".parse(), Ok(ImuSpec::None));
        assert_eq!("sim".parse(), Ok(ImuSpec::Sim));
        assert_eq!("bus".parse(), Ok(ImuSpec::Bus { id: 200 }));
        assert_eq!("bus:7".parse(), Ok(ImuSpec::Bus { id: 7 }));
        let e = "bus:254".parse::<ImuSpec>().unwrap_err();
        assert!(e.contains("a bus id is 0 to 253"), "{e}");
        assert_eq!(
            "mpu9150:/dev/i2c-1@0x69".parse(),
            Ok(ImuSpec::Mpu {
                model: 9150,
                bus: "/dev/i2c-1".into(),
                address: 0x69
            })
        );
        assert_eq!(
            "mpu6050:/dev/i2c-1".parse::<ImuSpec>().map(|s| match s {
                ImuSpec::Mpu { address, .. } => address,
                _ => 0,
            }),
            Ok(0x68)
        );
        let e = "bno055:/dev/i2c-1".parse::<ImuSpec>().unwrap_err();
        assert!(
            e.contains("unknown IMU `bno055`") && e.contains("mpu6050"),
            "{e}"
        );
        let e = "mpu6050:/dev/i2c-1@0x70".parse::<ImuSpec>().unwrap_err();
        assert!(e.contains("0x68 or 0x69"), "{e}");
        assert!("mpu6050:"
            .parse::<ImuSpec>()
            .unwrap_err()
            .contains("no I2C bus"));
        assert!("imu"
            .parse::<ImuSpec>()
            .unwrap_err()
            .contains("expected `none`"));
    }

    /// A register file standing in for the chip: WHO_AM_I, and the 14 data
    /// bytes a read from ACCEL_XOUT_H returns; writes are recorded.
    struct FakeMpu {
        who: u8,
        data: [i16; 7],
        writes: Vec<(u8, u8)>,
        fail_reads_after: Option<usize>,
        reads: usize,
    }

    impl Registers for FakeMpu {
        fn write_register(&mut self, register: u8, value: u8) -> Result<(), String> {
            self.writes.push((register, value));
            Ok(())
        }

        fn read_registers(&mut self, register: u8, out: &mut [u8]) -> Result<(), String> {
            self.reads += 1;
            if self.fail_reads_after.is_some_and(|n| self.reads > n) {
                return Err("I2C read of register 0x3b: Remote I/O error".into());
            }
            match register {
                0x75 => out[0] = self.who,
                0x3B => {
                    for (k, w) in self.data.iter().enumerate() {
                        out[2 * k..2 * k + 2].copy_from_slice(&w.to_be_bytes());
                    }
                }
                r => return Err(format!("unexpected read of 0x{r:02x}")),
            }
            Ok(())
        }
    }

    fn fake(data: [i16; 7]) -> FakeMpu {
        FakeMpu {
            who: 0x68,
            data,
            writes: Vec::new(),
            fail_reads_after: None,
            reads: 0,
        }
    }

    #[test]
    fn mpu_start_configures_the_chip_and_converts_raw_words() {
        // Tilted 30° in roll: gravity (1 g = 16384 LSB) on y and z; the gyro
        // reads a constant 131 LSB (1 °/s) on x: its bias, removed at start.
        let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
        let ay = (16384.0 * s).round() as i16;
        let az = (16384.0 * c).round() as i16;
        let mut mpu = Mpu::start(fake([0, ay, az, 0, 131, 0, 0]), 6050).unwrap();
        assert_eq!(
            mpu.regs.writes,
            vec![(0x6B, 0x01), (0x19, 0), (0x1A, 3), (0x1B, 0), (0x1C, 0)]
        );
        assert!((mpu.gyro_bias[0] - 1f64.to_radians()).abs() < 1e-12);
        let (gyro, accel) = mpu.sample().unwrap();
        // 1 LSB of the accelerometer is 0.0006 m/s²: the rounding above.
        assert!((accel[1] - G * s).abs() < 1e-3 && (accel[2] - G * c).abs() < 1e-3);
        // The bias is a mean of 100 equal samples: equal to them but for rounding.
        assert!(gyro.iter().all(|g| g.abs() < 1e-12), "{gyro:?}");
        let mut f = ComplementaryFilter::new(FILTER_TIME_CONSTANT);
        let [roll, pitch] = f.update(gyro, accel, 0.01);
        assert!((roll.to_degrees() - 30.0).abs() < 0.01, "{roll}");
        assert!(pitch.abs() < 1e-9);
    }

    #[test]
    fn mpu_errors_name_the_register_or_the_chip() {
        let mut wrong = fake([0; 7]);
        wrong.who = 0x00;
        let e = Mpu::start(wrong, 9150).err().unwrap();
        assert!(
            e.contains("WHO_AM_I reads 0x00") && e.contains("MPU-9150"),
            "{e}"
        );
        let mut failing = fake([0, 0, 16384, 0, 0, 0, 0]);
        failing.fail_reads_after = Some(1 + BIAS_SAMPLES);
        let mut mpu = Mpu::start(failing, 6050).unwrap();
        let e = mpu.sample().unwrap_err();
        assert!(e.contains("register 0x3b"), "{e}");
    }
}
