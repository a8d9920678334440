//! The cell-table file: bit-exact round trip; a corrupted, truncated,
//! over-long, wrong-version or wrong-magic file and a table of another robot
//! are all refused with the right error and a clear message.

use std::path::PathBuf;
use std::sync::OnceLock;

use reachguard::cells::{CellTable, FORMAT_VERSION, GridSpec, TableFileError};
use reachguard::interval::Interval;
use reachguard::robot::{PUMA560_TOML, RobotModel};

fn table() -> &'static (RobotModel, CellTable) {
    static T: OnceLock<(RobotModel, CellTable)> = OnceLock::new();
    T.get_or_init(|| {
        let model = RobotModel::puma560();
        let spec = GridSpec::parse("4x3x2x2", &model).unwrap();
        let t = CellTable::build(&model, &spec, |_, _| {}).unwrap();
        (model, t)
    })
}

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reachguard-cells-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn round_trip_is_bit_exact() {
    let (model, t) = table();
    let path = temp_path("roundtrip.bin");
    let written = t.save(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(written as usize, bytes.len());
    assert_eq!(bytes, t.to_bytes());
    let back = CellTable::load(&path, model).unwrap();
    assert_eq!(back.to_bytes(), bytes);
    assert_eq!(back.cell_count(), t.cell_count());
    assert_eq!(back.spec(), t.spec());
    for c in 0..t.cell_count() {
        assert_eq!(back.cell(c), t.cell(c));
        assert_eq!(back.cell_box(c), t.cell_box(c));
    }
    let q: Vec<Interval> = [0.0, 0.7, -1.0, 0.2, 0.4, 0.0]
        .iter()
        .map(|&x| Interval::centered(x, 0.3))
        .collect();
    assert_eq!(back.lookup(&q).unwrap(), t.lookup(&q).unwrap());
    // no temporary file left behind
    let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp."))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn any_flipped_byte_is_refused() {
    let (model, t) = table();
    let bytes = t.to_bytes();
    // the data region: a checksum error
    for &pos in &[300usize, bytes.len() / 2, bytes.len() - 9] {
        let mut b = bytes.clone();
        b[pos] ^= 0x01;
        let err = CellTable::from_bytes(&b, model).unwrap_err();
        assert!(
            matches!(err, TableFileError::Checksum { .. }),
            "byte {pos}: {err}"
        );
        assert!(err.to_string().contains("corrupted"), "{err}");
    }
    // every single byte of the header and the checksum: refused somehow
    for pos in (0..300).chain(bytes.len() - 8..bytes.len()) {
        let mut b = bytes.clone();
        b[pos] ^= 0x10;
        assert!(
            CellTable::from_bytes(&b, model).is_err(),
            "flipped byte {pos} accepted"
        );
    }
}

#[test]
fn truncated_and_overlong_files_are_refused() {
    let (model, t) = table();
    let bytes = t.to_bytes();
    for len in [0usize, 5, 11, 40, 100, bytes.len() / 2, bytes.len() - 1] {
        let err = CellTable::from_bytes(&bytes[..len], model).unwrap_err();
        assert!(
            matches!(err, TableFileError::Truncated { .. }),
            "length {len}: {err}"
        );
        assert!(err.to_string().contains("truncated"), "{err}");
    }
    let mut long = bytes.clone();
    long.extend_from_slice(&[0; 3]);
    let err = CellTable::from_bytes(&long, model).unwrap_err();
    assert!(matches!(err, TableFileError::TrailingData { .. }), "{err}");
}

#[test]
fn wrong_magic_and_version_are_refused() {
    let (model, t) = table();
    let mut b = t.to_bytes();
    b[0] = b'X';
    let err = CellTable::from_bytes(&b, model).unwrap_err();
    assert!(matches!(err, TableFileError::BadMagic { .. }), "{err}");
    assert!(err.to_string().contains("not a reachguard cell table"));
    let err = CellTable::from_bytes(b"{\"json\": true}", model).unwrap_err();
    assert!(matches!(err, TableFileError::BadMagic { .. }), "{err}");

    let mut b = t.to_bytes();
    b[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let err = CellTable::from_bytes(&b, model).unwrap_err();
    match &err {
        TableFileError::UnsupportedVersion { found, supported } => {
            assert_eq!((*found, *supported), (FORMAT_VERSION + 1, FORMAT_VERSION));
        }
        other => panic!("expected UnsupportedVersion, got {other}"),
    }
    assert!(
        err.to_string()
            .contains(&format!("version {}", FORMAT_VERSION + 1)),
        "{err}"
    );
}

#[test]
fn a_modified_robot_file_is_refused() {
    let (model, t) = table();
    let path = temp_path("robot.bin");
    t.save(&path).unwrap();
    // same numbers, different file: a different hash
    let commented =
        RobotModel::from_toml_str(&format!("{PUMA560_TOML}\n# tuned\n"), "<edited>").unwrap();
    let err = CellTable::load(&path, &commented).unwrap_err();
    match &err {
        TableFileError::RobotHashMismatch { table, robot } => {
            assert_eq!(*table, model.source_hash);
            assert_eq!(*robot, commented.source_hash);
        }
        other => panic!("expected RobotHashMismatch, got {other}"),
    }
    assert!(err.to_string().contains("rebuild"), "{err}");
    // a real parameter change
    let heavier = RobotModel::from_toml_str(
        &PUMA560_TOML.replace("mass = 4.8", "mass = 5.0"),
        "<heavier>",
    )
    .unwrap();
    assert!(matches!(
        CellTable::load(&path, &heavier),
        Err(TableFileError::RobotHashMismatch { .. })
    ));
    // same file hash, parameters modified in memory
    let mut tampered = model.clone();
    tampered.links[2].mass = 5.0;
    let err = CellTable::load(&path, &tampered).unwrap_err();
    assert!(
        matches!(err, TableFileError::ParameterMismatch { .. }),
        "{err}"
    );
    // friction is evaluated online: switching it on in memory is accepted
    let mut with_friction = model.clone();
    with_friction.friction = true;
    assert!(
        CellTable::load(&path, &with_friction)
            .unwrap()
            .has_friction()
    );
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let (model, _) = table();
    let path = temp_path("does-not-exist.bin");
    let err = CellTable::load(&path, model).unwrap_err();
    assert!(matches!(err, TableFileError::Io { .. }));
    assert!(err.to_string().contains("does-not-exist.bin"), "{err}");
}
