// A model! error: duplicate name.
havoc_macros::model! {
    model bad {
        param k: stiffness = 1.0e4 N/m;
        input base: x;
        mass m1 = 1 kg;
        mass m1 = 2 kg;
        link s: base -- m1 { k = k }
    }
}

fn main() {}
