//! `config/paper.toml` spells out every key of the environment's configuration with the
//! paper's values; it must stay equal to the defaults.

use env::EnvConfig;

#[test]
fn the_paper_toml_is_the_default_configuration() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/config/paper.toml");
    let text = std::fs::read_to_string(path).expect("config/paper.toml");
    let parsed: EnvConfig = toml::from_str(&text).expect("valid TOML");
    assert_eq!(
        parsed,
        EnvConfig::default(),
        "regenerate with toml::to_string(&EnvConfig::default())"
    );
    parsed.validate().unwrap();
}

#[test]
fn a_bad_key_in_the_file_is_named() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/config/paper.toml");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("ws = [6.0, 7.0]", "ws = [7.0, 6.0]");
    let parsed: EnvConfig = toml::from_str(&text).unwrap();
    assert_eq!(parsed.validate().unwrap_err().key, "inflow.ws");
    let text = text.replace("[errors.power]", "[errors.torque]");
    let e = toml::from_str::<EnvConfig>(&text).unwrap_err();
    assert!(e.to_string().contains("torque"), "{e}");
}
