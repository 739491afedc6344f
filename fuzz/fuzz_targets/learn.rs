//! Reading and learning any bytes, as CSV or JSON Lines, with or without time stamps:
//! a summary or an error, never a panic.
#![no_main]

use anticipate::Forgetting;
use anticipate_stream::input::{Columns, Format};
use anticipate_stream::scales::ScaleFreeOptions;
use anticipate_stream::session::{run_on, Options};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&flags, bytes)) = data.split_first() else { return };
    let columns = Columns {
        sensation: vec!["x".into(), "y".into()],
        reward: "r".into(),
        time: (flags & 2 != 0).then(|| "t".into()),
    };
    let mut options = Options::new(columns);
    options.format = Some(if flags & 1 == 0 { Format::Csv } else { Format::Jsonl });
    let gamma = 0.9;
    options.parameters = options.parameters.forgetting(if flags & 4 == 0 {
        Forgetting::Discount { gamma }
    } else {
        Forgetting::Power { gamma }
    });
    options.online = flags & 8 != 0;
    options.skip_invalid = flags & 16 != 0;
    options.many = (flags & 32 != 0).then_some(4);
    if flags & 64 != 0 {
        // Scale-free with every range given (standard input cannot be measured), some tiny.
        options.scale_free = Some(ScaleFreeOptions {
            spec: anticipate::ScaleFree::new(),
            given: vec![("x".into(), 500.0), ("y".into(), 1e-300), ("r".into(), 1e-9)],
        });
    }
    let _ = run_on(&options, "fuzz", Box::new(std::io::Cursor::new(bytes.to_vec())), Box::new(std::io::sink()));
});
