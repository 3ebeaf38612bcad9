// A model! error: syntax missing dashes.
havoc_macros::model! {
    model bad {
        param k: stiffness = 1.0e4 N/m;
        input base: x;
        mass m1 = 1 kg;
        link s: base - m1 { k = k }
    }
}

fn main() {}
