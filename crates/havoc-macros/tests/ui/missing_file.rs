// A model! error: the model file does not exist.
havoc_macros::model!("no/such/model.havoc");

fn main() {}
