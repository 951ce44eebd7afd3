//! Signed participant links (`--token-secret`): a link's `token` is the
//! HMAC-SHA256 of the participant's id under the researcher's secret, in
//! lowercase hex, so a guessed or edited address is not a participant.

use hmac::{Hmac, KeyInit, Mac};
use sha2::Sha256;

type HmacSha256 = Hmac<Sha256>;

fn mac(secret: &[u8], id: &str) -> HmacSha256 {
    let mut m = HmacSha256::new_from_slice(secret).expect("HMAC takes a key of any length");
    m.update(id.as_bytes());
    m
}

/// The token of `id`'s link.
pub fn token(secret: &[u8], id: &str) -> String {
    mac(secret, id).finalize().into_bytes().iter().map(|b| format!("{b:02x}")).collect()
}

/// Whether `token` is `id`'s, compared in constant time.
pub fn verify(secret: &[u8], id: &str, token: &str) -> bool {
    if token.len() != 64 || !token.bytes().all(|b| b.is_ascii_hexdigit()) {
        return false;
    }
    let bytes: Vec<u8> = (0..32).map(|i| u8::from_str_radix(&token[2 * i..2 * i + 2], 16).unwrap_or(0)).collect();
    mac(secret, id).verify_slice(&bytes).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_is_the_ids_hmac() {
        // RFC 4231's test case 2.
        assert_eq!(token(b"Jefe", "what do ya want for nothing?"), "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
        let t = token(b"secret", "P07");
        assert!(verify(b"secret", "P07", &t));
        assert!(!verify(b"secret", "P08", &t));
        assert!(!verify(b"other", "P07", &t));
        assert!(!verify(b"secret", "P07", &t[..63]));
        assert!(!verify(b"secret", "P07", &t.to_uppercase().replace('A', "g")));
    }
}
