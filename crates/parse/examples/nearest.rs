//! Prints the class a word backs off to through the word vectors (scripts/fetch-glove.sh):
//! `cargo run --release -p clarifind-parse --example nearest -- ipad thermos`.
use clarifind_core::Schema;
use clarifind_parse::vectors::{default_dir, NearestClass, WordVectors};
fn main() {
    let Some(dir) = default_dir() else {
        eprintln!("no word vectors: run scripts/fetch-glove.sh");
        std::process::exit(1);
    };
    let schema = Schema::default_schema();
    let class = schema.type_id("class").expect("class type");
    let v = WordVectors::load(&dir).expect("readable vectors");
    let n = NearestClass::new(v, &schema, class);
    for w in std::env::args().skip(1) {
        match n.nearest(&w) {
            Some((val, c)) => println!(
                "{w} -> {} ({c:.3})",
                schema.feature_type(class).values[val.0].name
            ),
            None => println!(
                "{w} -> nothing within {}",
                clarifind_parse::vectors::MIN_SIMILARITY
            ),
        }
    }
}
