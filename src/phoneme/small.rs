//! A fixed-capacity UTF-8 string on the stack, so that normalising a symbol never allocates.

/// Up to `N` bytes of UTF-8, always valid; pushes that do not fit are refused.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct SmallStr<const N: usize> {
    buf: [u8; N],
    len: usize,
}

impl<const N: usize> SmallStr<N> {
    /// An empty string.
    pub(crate) const fn new() -> Self {
        Self { buf: [0; N], len: 0 }
    }

    /// Appends `c`; returns `false` (and leaves the string unchanged) when it does not fit.
    pub(crate) fn push(&mut self, c: char) -> bool {
        let mut tmp = [0u8; 4];
        self.push_str(c.encode_utf8(&mut tmp))
    }

    /// Appends `s`; returns `false` (and leaves the string unchanged) when it does not fit.
    pub(crate) fn push_str(&mut self, s: &str) -> bool {
        let end = self.len.saturating_add(s.len());
        match self.buf.get_mut(self.len..end) {
            Some(dst) => {
                dst.copy_from_slice(s.as_bytes());
                self.len = end;
                true
            }
            None => false,
        }
    }

    /// Copies as much of `s` as fits, cut at a character boundary; the flag says whether it was cut.
    pub(crate) fn truncated(s: &str) -> (Self, bool) {
        let mut out = Self::new();
        for c in s.chars() {
            if !out.push(c) {
                return (out, true);
            }
        }
        (out, false)
    }

    /// The contents.
    pub(crate) fn as_str(&self) -> &str {
        self.buf
            .get(..self.len)
            .and_then(|b| std::str::from_utf8(b).ok())
            .unwrap_or("")
    }

    /// Whether nothing has been pushed.
    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl<const N: usize> std::fmt::Debug for SmallStr<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self.as_str(), f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_overflow_and_truncates_on_char_boundary() {
        let mut s = SmallStr::<4>::new();
        assert!(s.push('a'));
        assert!(s.push('ɪ')); // 2 bytes
        assert!(!s.push('ɪ')); // would need 5
        assert!(s.push('b'));
        assert_eq!(s.as_str(), "aɪb");
        let (t, cut) = SmallStr::<3>::truncated("ɪɪɪ");
        assert!(cut);
        assert_eq!(t.as_str(), "ɪ");
    }
}
