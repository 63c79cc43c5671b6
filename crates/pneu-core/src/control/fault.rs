//! [`Fault`]: the fault flags every controller returns with its command.

/// A set of fault flags (a bit set). `Fault::NONE` when the sample was valid.
///
/// On any fault a controller returns its documented safe command for that sample and recovers
/// by itself at the first valid sample.
///
/// ```
/// use pneu_core::control::Fault;
/// let f = Fault::NON_FINITE_MEASUREMENT | Fault::POSITION_OUT_OF_RANGE;
/// assert!(f.contains(Fault::POSITION_OUT_OF_RANGE));
/// assert!(f.is_fault() && !Fault::NONE.is_fault());
/// ```
///
/// `{:?}` names the flags:
///
/// ```
/// use pneu_core::control::Fault;
/// let f = Fault::NON_FINITE_MEASUREMENT | Fault::POSITION_OUT_OF_RANGE;
/// assert_eq!(format!("{f:?}"), "Fault(NON_FINITE_MEASUREMENT | POSITION_OUT_OF_RANGE)");
/// assert_eq!(format!("{:?}", Fault::NONE), "Fault(NONE)");
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Fault(u8);

impl Fault {
    /// No fault.
    pub const NONE: Fault = Fault(0);
    /// A measurement is NaN or infinite.
    pub const NON_FINITE_MEASUREMENT: Fault = Fault(1);
    /// A pressure is `<= 0` Pa or above the plausible maximum (twice the supply).
    pub const PRESSURE_OUT_OF_RANGE: Fault = Fault(2);
    /// The position is at or beyond the stroke limits.
    pub const POSITION_OUT_OF_RANGE: Fault = Fault(4);
    /// The reference is non-finite or outside its physical range.
    pub const INVALID_REFERENCE: Fault = Fault(8);
    /// The velocity magnitude exceeds the plausible maximum.
    pub const VELOCITY_OUT_OF_RANGE: Fault = Fault(16);
    /// The law computed a non-finite term from inputs that passed every check: a backstop
    /// (issue 19, R10); the parameters' plausible ranges keep it from happening.
    pub const NON_FINITE_OUTPUT: Fault = Fault(32);

    /// Every flag with its name, in bit order (Python's `pneu.Fault` has the same members;
    /// a test holds them equal).
    pub const FLAGS: [(&'static str, Fault); 6] = [
        ("NON_FINITE_MEASUREMENT", Fault::NON_FINITE_MEASUREMENT),
        ("PRESSURE_OUT_OF_RANGE", Fault::PRESSURE_OUT_OF_RANGE),
        ("POSITION_OUT_OF_RANGE", Fault::POSITION_OUT_OF_RANGE),
        ("INVALID_REFERENCE", Fault::INVALID_REFERENCE),
        ("VELOCITY_OUT_OF_RANGE", Fault::VELOCITY_OUT_OF_RANGE),
        ("NON_FINITE_OUTPUT", Fault::NON_FINITE_OUTPUT),
    ];

    /// The raw bits (for logging).
    #[inline]
    pub const fn bits(self) -> u8 {
        self.0
    }
    /// Rebuilds a flag set from [`Fault::bits`].
    #[inline]
    pub const fn from_bits(bits: u8) -> Fault {
        Fault(bits & 0x3f)
    }
    /// `true` if any flag is set.
    #[inline]
    pub const fn is_fault(self) -> bool {
        self.0 != 0
    }
    /// `true` if every flag of `other` is set in `self`.
    #[inline]
    pub const fn contains(self, other: Fault) -> bool {
        self.0 & other.0 == other.0
    }
}

impl core::fmt::Debug for Fault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Fault(")?;
        if !self.is_fault() {
            f.write_str("NONE")?;
        }
        let mut sep = "";
        for (name, flag) in Fault::FLAGS {
            if self.contains(flag) {
                write!(f, "{sep}{name}")?;
                sep = " | ";
            }
        }
        f.write_str(")")
    }
}

impl core::ops::BitOr for Fault {
    type Output = Fault;
    #[inline]
    fn bitor(self, rhs: Fault) -> Fault {
        Fault(self.0 | rhs.0)
    }
}

impl core::ops::BitOrAssign for Fault {
    #[inline]
    fn bitor_assign(&mut self, rhs: Fault) {
        self.0 |= rhs.0;
    }
}
