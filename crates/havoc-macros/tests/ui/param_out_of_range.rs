// A model! error: param out of range.
havoc_macros::model! {
    model bad {
        param k: stiffness = 1.0e4 N/m;
        input base: x;
        mass m1 = 1 kg;
        link s: base -- m1 { k = k }
        param a: angle = 200 deg in 0 deg..=90 deg;
    }
}

fn main() {}
